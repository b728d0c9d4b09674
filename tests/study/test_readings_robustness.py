"""claim_robustness and choose_fit on constructed verdict tables."""
from __future__ import annotations

import itertools

import pandas as pd

from motorde.analysis.claims import NOT_REPRODUCED, NOT_TESTED, PARTLY, REPRODUCED
from motorde.study.scoring import choose_fit, claim_robustness

LABELS = {"A": ("a0", "a1"), "B": ("b0", "b1"), "C": ("c0", "c1")}


def _factorial() -> pd.DataFrame:
    rows = []
    for i, (a, b, c) in enumerate(itertools.product((-1, 1), repeat=3)):
        rows.append({"point": f"f{i}", "phase": "followup", "code_A": a, "code_B": b, "code_C": c,
                     # X holds exactly when A is at its alternative level
                     "verdict_X": REPRODUCED if a > 0 else PARTLY,
                     # Y holds only when A and B both are at their alternatives (an interaction)
                     "verdict_Y": REPRODUCED if a > 0 and b > 0 else NOT_REPRODUCED,
                     "verdict_N": NOT_REPRODUCED, "verdict_U": NOT_TESTED,
                     "verdict_E": REPRODUCED if c < 0 else NOT_TESTED,
                     "fit_loss": 1.0 + (a + 1) + 0.1 * (b + 1) + 0.01 * i})
    return pd.DataFrame(rows)


def _rob(d: pd.DataFrame) -> pd.DataFrame:
    return claim_robustness(d, ["A", "B", "C"], LABELS).set_index("claim")


def test_columns_are_the_issues():
    assert list(claim_robustness(_factorial(), ["A", "B", "C"], LABELS).columns) == \
        ["claim", "points_tested", "points_holding", "factors_that_decide"]


def test_a_claim_decided_by_one_factor_names_it_and_its_holding_level():
    r = _rob(_factorial()).loc["X"]
    assert (r.points_tested, r.points_holding) == (8, 4)
    assert r.factors_that_decide == "A=a1 (4 pairs)"   # every one-factor pair across A flips it


def test_an_interaction_names_both_factors():
    r = _rob(_factorial()).loc["Y"]
    assert r.points_holding == 2
    assert r.factors_that_decide == "A=a1 (2 pairs); B=b1 (2 pairs)"


def test_never_holding_untested_and_always_holding_claims():
    r = _rob(_factorial())
    assert r.loc["N"].factors_that_decide == "none: holds at no point of the design"
    assert r.loc["U"].points_tested == 0 and r.loc["U"].factors_that_decide == "none: not tested at any point"
    assert (r.loc["E"].points_tested, r.loc["E"].points_holding) == (4, 4)
    assert r.loc["E"].factors_that_decide == "none: holds at every point tested"


def test_without_one_factor_pairs_the_shared_levels_of_the_holding_points_are_named():
    # a half fraction (C = A*B): no two points differ in one factor only
    d = _factorial()
    d = d[d["code_C"] == d["code_A"] * d["code_B"]].reset_index(drop=True)
    r = _rob(d).loc["X"]
    assert r.points_holding == 2
    assert r.factors_that_decide == "A=a1 (shared by every holding point)"


def test_the_fit_is_the_lowest_fit_loss():
    assert choose_fit(_factorial())["point"] == "f0"


def test_an_expected_claim_without_verdicts_is_reported_untested():
    r = claim_robustness(_factorial(), ["A", "B", "C"], LABELS, expected=["X", "D1"]).set_index("claim")
    assert r.loc["D1"].points_tested == 0 and "no experiment" in r.loc["D1"].factors_that_decide
    assert r.loc["X"].points_holding == 4


def _two_blocks() -> pd.DataFrame:
    """The study's layout: a baseline, then each block varying its own factors with the other's at
    the default. DC factor A decides C5 (it holds only at A's alternative); the CVT block's points
    leave the DC experiments at the default, so C5 never holds there, and a block-blind reading
    would call the CVT factor K "shared by every holding point"."""
    rows = [{"point": "default", "phase": "baseline", "block": float("nan"), "code_A": -1, "code_B": -1, "code_K": -1,
             "verdict_C5": NOT_REPRODUCED, "verdict_D1": NOT_REPRODUCED}]
    for i, (a, b) in enumerate(itertools.product((-1, 1), repeat=2)):
        rows.append({"point": f"s{i}", "phase": "screening", "block": "dc_motor", "code_A": a, "code_B": b,
                     "code_K": -1, "verdict_C5": REPRODUCED if a > 0 else NOT_REPRODUCED,
                     "verdict_D1": NOT_REPRODUCED})
    rows.append({"point": "c1", "phase": "screening", "block": "cvt", "code_A": -1, "code_B": -1, "code_K": 1,
                 "verdict_C5": NOT_REPRODUCED, "verdict_D1": REPRODUCED})
    return pd.DataFrame(rows)


def test_a_claim_is_judged_by_its_own_blocks_points_and_factors():
    labels = {"A": ("a0", "a1"), "B": ("b0", "b1"), "K": ("k0", "k1")}
    d = _two_blocks()
    blocks = {"dc_motor": ["A", "B"], "cvt": ["K"]}
    r = claim_robustness(d, ["A", "B", "K"], labels, blocks=blocks).set_index("claim")
    # C5: the baseline and the 4 DC points; the CVT point is a repeat of the baseline for it
    assert (r.loc["C5"].points_tested, r.loc["C5"].points_holding) == (5, 2)
    assert r.loc["C5"].factors_that_decide == "A=a1 (3 pairs)" and "K" not in r.loc["C5"].factors_that_decide
    # D1: the baseline and the CVT point, decided by K (one pair: default vs c1)
    assert (r.loc["D1"].points_tested, r.loc["D1"].points_holding) == (2, 1)
    assert r.loc["D1"].factors_that_decide == "K=k1 (1 pair)"
    # without the blocks every point and factor counts (the old, confounded reading)
    blind = claim_robustness(d, ["A", "B", "K"], labels).set_index("claim")
    assert blind.loc["C5"].points_tested == 6


def test_a_claim_over_two_blocks_is_judged_on_both_and_a_table_verdict_on_its_own():
    """With the blocks' experiments: C3 (Exp 1 against NSGA-II of Exp 4) counts the DC block and
    the Exp 4 block; T5 (Exp 4 alone) only the Exp 4 block, whose factor E decides it."""
    labels = {"A": ("a0", "a1"), "B": ("b0", "b1"), "E": ("e0", "e1")}
    rows = [{"point": "default", "phase": "baseline", "block": float("nan"), "code_A": -1, "code_B": -1, "code_E": -1,
             "verdict_C3": NOT_REPRODUCED, "verdict_T5": NOT_REPRODUCED}]
    for i, (a, b) in enumerate(itertools.product((-1, 1), repeat=2)):
        rows.append({"point": f"s{i}", "phase": "screening", "block": "dc_motor", "code_A": a, "code_B": b,
                     "code_E": -1, "verdict_C3": REPRODUCED if a > 0 else NOT_REPRODUCED,
                     "verdict_T5": NOT_REPRODUCED})
    rows.append({"point": "e1", "phase": "screening", "block": "exp4", "code_A": -1, "code_B": -1, "code_E": 1,
                 "verdict_C3": REPRODUCED, "verdict_T5": REPRODUCED})
    d = pd.DataFrame(rows)
    blocks = {"dc_motor": ["A", "B"], "exp4": ["E"]}
    exps = {"dc_motor": {"exp1", "exp2", "exp3", "exp4"}, "exp4": {"exp4"}}
    r = claim_robustness(d, ["A", "B", "E"], labels, blocks=blocks, block_exps=exps).set_index("claim")
    assert (r.loc["C3"].points_tested, r.loc["C3"].points_holding) == (6, 3)
    # (e1 pairs with the baseline and with s0, the DC point at every default)
    assert r.loc["C3"].factors_that_decide == "A=a1 (3 pairs); E=e1 (2 pairs)"
    assert (r.loc["T5"].points_tested, r.loc["T5"].points_holding) == (6, 1)   # the DC block changes Exp 4 too
    assert r.loc["T5"].factors_that_decide == "E=e1 (2 pairs)"
