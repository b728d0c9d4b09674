"""CVT goal attainment (SLSQP) gives identical rows with --jobs 1 and --jobs 2.

SLSQP's iterates go through BLAS, whose summation order depends on its thread count; loky's
workers get fewer BLAS threads than the main process. Before every run was pinned to one BLAS
thread, --jobs 1 and --jobs 2 differed in 13 result columns of configs/cvt_goal_attainment.yaml
(iterations, phi1, phi2, the design itself) on this 2-core machine.
"""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from motorde.runner.overrides import load_with_base
from motorde.runner.runner import run_experiment
from tests.helpers import read_runs, result_columns

# starts two worker processes of its own: in one xdist group with the other modules that do, so
# that two of them never run at once on a 2-core machine (tests/conftest.py)
pytestmark = pytest.mark.xdist_group("spawns_workers")

ROOT = Path(__file__).resolve().parents[2]


def _raw() -> dict:
    raw = load_with_base(ROOT / "configs" / "cvt_goal_attainment.yaml")
    raw["experiment"] = "cvt_det"
    raw["algorithms"] = [{"name": "goal_attainment", "protocols": ["table_II"]}]
    return raw


def test_goal_attainment_rows_do_not_depend_on_jobs(tmp_path):
    run_experiment(_raw(), out=str(tmp_path / "j1"), jobs=1)
    run_experiment(_raw(), out=str(tmp_path / "j2"), jobs=2, backend="loky")
    one = result_columns(read_runs(tmp_path / "j1" / "cvt_det" / "runs.csv"))
    two = result_columns(read_runs(tmp_path / "j2" / "cvt_det" / "runs.csv"))
    assert len(one) == 10  # Table II's ten runs
    pd.testing.assert_frame_equal(one, two, check_exact=True)
