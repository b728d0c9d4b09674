"""Design bounds at the documented limit (+-1e200) run without a RuntimeWarning for every on-line
algorithm (bounds of +-1e308, which overflowed p_max - p_min, are refused by validation; issue 13,
defect 5)."""
from __future__ import annotations

import warnings

import pytest

from tests.helpers import small_raw


@pytest.mark.parametrize("algorithm, engine", [("mde", "numpy"), ("mde", "numba"), ("nsga2", "numpy"),
                                               ("pso", "numpy")])
def test_bounds_at_the_limit_do_not_warn(tmp_path, algorithm, engine):
    from motorde.families.dc_motor.loop import BOUND_LIMIT
    from motorde.runner.runner import run_experiment

    raw = small_raw("wide", seeds=1, G_max=3, oracle=False,
                    bounds={"p_min": [-BOUND_LIMIT] * 6, "p_max": [BOUND_LIMIT] * 6})
    raw["optimiser"]["engine"] = engine
    if algorithm != "mde":
        raw["algorithms"] = [{"name": algorithm}]
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)  # any module, not only motorde's
        report = run_experiment(raw, out=str(tmp_path))
    assert len(report.frame) == 1
