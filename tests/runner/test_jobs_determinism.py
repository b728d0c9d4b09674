"""No number depends on scheduling: --jobs 1, --jobs 2 (loky), threading and sequential give
identical result columns (measurement noise on, so both random streams are exercised)."""
from __future__ import annotations

import pandas as pd
import pytest

from motorde.runner.runner import run_experiment
from tests.helpers import read_runs, result_columns, small_raw

# starts two worker processes of its own: in one xdist group with the other modules that do, so
# that two of them never run at once on a 2-core machine (tests/conftest.py)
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
