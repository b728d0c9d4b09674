"""Main effects, factor ranking and better levels on a constructed design whose answer is known."""
from __future__ import annotations

import itertools

import numpy as np
import pandas as pd

from motorde.study.scoring import better_levels, main_effects, rank_factors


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

from motorde.study.scoring import choose_fit, followup_plan  # noqa: E402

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
