"""``runner.parallel``: no number depends on scheduling. --jobs 1, --jobs 2 (loky), threading and
sequential give identical result columns, for the DC motor (measurement noise on, so both random
streams are exercised) and for CVT goal attainment (SLSQP)."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from motorde.runner.overrides import load_with_base
from motorde.runner.runner import run_experiment
from tests.helpers import read_runs, result_columns, small_raw

pytestmark = pytest.mark.xdist_group("spawns_workers")


RAW = small_raw("det", seeds=3, G_max=8, plant={"noise_std": [0.0, 0.01, 0.001]})


@pytest.fixture(scope="module")
def serial(tmp_path_factory):
    out = tmp_path_factory.mktemp("serial")
    report = run_experiment(RAW, out=str(out), jobs=1)
    assert report.executed == 6  # 3 mde + 3 oracle (noise makes the oracle seed-dependent)
    return result_columns(read_runs(out / "det" / "runs.csv"))


@pytest.mark.parametrize("jobs,backend", [(2, "loky"), (2, "threading"), (1, "sequential")])
def test_same_results_whatever_the_schedule(serial, tmp_path, jobs, backend):
    run_experiment(RAW, out=str(tmp_path), jobs=jobs, backend=backend)
    got = result_columns(read_runs(tmp_path / "det" / "runs.csv"))
    pd.testing.assert_frame_equal(got, serial, check_exact=True)


def test_execution_options_are_not_in_the_run_key(serial, tmp_path):
    """A batch made with --jobs 2 is a cache hit for --jobs 1 (same run ids), not a recompute."""
    run_experiment(RAW, out=str(tmp_path), jobs=2, backend="threading")
    report = run_experiment(RAW, out=str(tmp_path), jobs=1)
    assert report.executed == 0 and report.skipped == 6


def test_different_seeds_differ(serial):
    mde = serial[serial["algorithm"] == "mde"]
    assert mde["mean_abs_error"].nunique() == 3


# --- CVT goal attainment ---
# CVT goal attainment (SLSQP) gives identical rows with --jobs 1 and --jobs 2.
#
# SLSQP's iterates go through BLAS, whose summation order depends on its thread count; loky's
# workers get fewer BLAS threads than the main process. Before every run was pinned to one BLAS
# thread, --jobs 1 and --jobs 2 differed in 13 result columns of configs/cvt_goal_attainment.yaml
# (iterations, phi1, phi2, the design itself) on this 2-core machine.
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
