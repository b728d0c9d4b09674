"""claim_robustness and choose_fit on constructed verdict tables."""
from __future__ import annotations

import itertools

import pandas as pd

from motorde.analysis.claims import NOT_REPRODUCED, NOT_TESTED, PARTLY, REPRODUCED
from motorde.analysis.readings import choose_fit, claim_robustness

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
