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
