"""``study.effects``: main effects, factor ranking and better levels on a constructed design whose
answer is known; claim_robustness and choose_fit on constructed verdict tables."""
from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from motorde.analysis.claims import NOT_REPRODUCED, NOT_TESTED, PARTLY, REPRODUCED
from motorde.study.effects import better_levels, choose_fit, claim_robustness, followup_plan, main_effects, rank_factors


def _design() -> pd.DataFrame:
    # full 2^3 factorial; y = 2 A - 0.5 B + 0 C + 1 exactly, so the main effect of A (mean at +1
    # minus mean at -1) is 2 * 2 = 4, of B -1 and of C 0; fit_loss falls with B
    rows = []
    for a, b, c in itertools.product((-1, 1), repeat=3):
        rows.append({"phase": "screening", "code_A": a, "code_B": b, "code_C": c,
                     "y": 2 * a - 0.5 * b + 1.0, "fit_loss": 3.0 - 0.25 * b, "z": np.nan if a > 0 else 1.0})
    return pd.DataFrame(rows)


def test_main_effects_have_the_constructed_signs_and_sizes():
    e = main_effects(_design(), ["A", "B", "C"], ["y"], phase="screening").set_index("factor")["effect"]
    assert np.isclose(e["A"], 4.0) and np.isclose(e["B"], -1.0) and np.isclose(e["C"], 0.0, atol=1e-12)


def test_a_response_missing_at_one_level_has_no_effect():
    e = main_effects(_design(), ["A"], ["z"]).iloc[0]
    assert e["n_high"] == 0 and np.isnan(e["effect"])


def test_factors_rank_by_standardised_effect():
    d = _design()
    eff = main_effects(d, ["C", "B", "A"], ["y", "fit_loss"])
    # y: |4|, |1|, 0 over std(y); fit_loss: only B moves it, so B gains but A's y effect is larger
    assert rank_factors(eff, d, ["y"]) == ["A", "B", "C"]
    assert rank_factors(eff, d, ["fit_loss"])[0] == "B"


def test_better_level_is_the_one_with_the_lower_fit_loss():
    d = _design()
    lv = better_levels(main_effects(d, ["A", "B", "C"], ["fit_loss"]))
    assert lv == {"A": -1, "B": 1, "C": -1}   # B at +1 lowers the loss; no effect keeps the default


# --- the protocol: the follow-up and the fit read the fit responses only --------------------------


PROTOCOL = {"fit": ["fit_loss"], "holdout": ["hold_t5_order", "hold_t68_agree", "stat_C1"],
            "nearly_implied": [], "exploratory": {"x": ["hold_t5_order"]},
            "ties": {"rank": "study_order", "level": "default", "fit": "first_point"}}
GROUPS = {"dc": ["A", "B", "C", "D", "E"], "x": ["P", "Q"]}


def _screening(seed: int) -> pd.DataFrame:
    """Two blocks of a 8-run two-level design each (fitted "dc" and exploratory "x"); fit_loss
    moves with D and B, the hold-out responses with every factor."""
    r = np.random.default_rng(seed)
    rows = [{"point": "default", "phase": "baseline", "block": "", **{f"code_{f}": -1 for f in "ABCDEPQ"}}]
    m = np.array(list(itertools.product((-1, 1), repeat=3)))
    for i, row in enumerate(m):
        codes = {"A": row[0], "B": row[1], "C": row[2], "D": row[0] * row[1], "E": row[0] * row[2]}
        rows.append({"point": f"s{i}", "phase": "screening", "block": "dc", **{f"code_{f}": -1 for f in "PQ"},
                     **{f"code_{k}": v for k, v in codes.items()}})
    for i, row in enumerate(m[:4, 1:]):
        rows.append({"point": f"e{i}", "phase": "screening", "block": "x", **{f"code_{f}": -1 for f in "ABCDE"},
                     "code_P": row[0], "code_Q": row[1]})
    d = pd.DataFrame(rows)
    d["fit_loss"] = 1.0 - 0.3 * d["code_D"] + 0.1 * d["code_B"] + 0.01 * r.random(len(d))
    d.loc[d["block"] == "x", "fit_loss"] = d.loc[0, "fit_loss"]   # the exploratory block moves no fit response
    for h in PROTOCOL["holdout"]:
        d[h] = r.normal(size=len(d)) + 2.0 * d["code_A"] - 1.5 * d["code_P"]
    return d


def _plan(d: pd.DataFrame):
    eff = pd.concat([main_effects(d[d["block"] == b], f, ["fit_loss"] + PROTOCOL["holdout"], "screening")
                     for b, f in GROUPS.items()], ignore_index=True)
    return followup_plan(d, eff, GROUPS, PROTOCOL, ["dc"], 3, "best")


def test_the_followup_of_a_fitted_block_ranks_on_the_fit_responses():
    tops, fixed = _plan(_screening(0))
    assert tops["dc"][:2] == ["D", "B"]            # the two that move fit_loss, by size
    assert tops["x"] == ["P", "Q"]                 # exploratory: on its own responses
    assert fixed["dc"]["D"] == 1 and fixed["dc"]["B"] == -1 and fixed["x"] == {}


def test_permuting_the_holdout_responses_leaves_the_followup_and_the_fit_unchanged():
    d = _screening(1)
    tops, fixed = _plan(d)
    fit = choose_fit(d, ["dc"])["point"]
    r = np.random.default_rng(2)
    for _ in range(20):
        p = d.copy()
        for h in PROTOCOL["holdout"]:
            p[h] = r.permutation(p[h].to_numpy())     # hold-out responses shuffled across the points
        t2, f2 = _plan(p)
        assert t2["dc"] == tops["dc"] and f2 == fixed
        assert choose_fit(p, ["dc"])["point"] == fit
    # the check can fail: permuting the fit response does change the ranking
    changed = False
    for _ in range(20):
        p = d.copy()
        p["fit_loss"] = r.permutation(p["fit_loss"].to_numpy())
        changed |= _plan(p)[0]["dc"] != tops["dc"]
    assert changed


def test_the_fit_is_chosen_among_the_fitted_blocks_and_the_first_point_on_a_tie():
    d = _screening(3)
    d.loc[d["point"] == "e1", "fit_loss"] = -5.0             # an exploratory point never wins the fit
    assert choose_fit(d, ["dc"])["block"] in ("dc", "")
    tie = d.copy()
    tie["fit_loss"] = 1.0
    assert choose_fit(tie, ["dc"])["point"] == "default"


def test_a_factor_of_more_levels_has_an_effect_per_level_and_its_best_level():
    d = pd.DataFrame({"phase": "screening", "code_M": [-1, 1, 2, 3], "M": ["a", "b", "c", "d"],
                      "fit_loss": [1.0, 1.2, 0.7, 0.9]})
    e = main_effects(d, ["M"], ["fit_loss"], "screening")
    assert e["level"].tolist() == ["b", "c", "d"] and np.allclose(e["effect"], [0.2, -0.3, -0.1])
    assert better_levels(e) == {"M": 2}
    assert better_levels(main_effects(d.assign(fit_loss=[0.5, 1, 1, 1]), ["M"], ["fit_loss"])) == {"M": -1}


# --- claim robustness ---
# claim_robustness and choose_fit on constructed verdict tables.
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
