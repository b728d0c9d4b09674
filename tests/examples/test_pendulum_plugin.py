"""examples/pendulum_plugin, as a user gets it: ``pip install``-ed (its entry point, no --plugin),
then run at 2 seeds at ``--jobs 2`` and on a Dask cluster of two worker processes, and read with
``motorde stats``, ``compare`` and ``plot``."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tests.helpers import install_package, process_cluster, read_runs, result_columns, run_cli, with_path

pytest.importorskip("sympy")  # the plugin derives its Jacobians with it
pytest.importorskip("distributed")

# loky and Dask worker processes of their own: with the other modules that start workers, one at a time
pytestmark = pytest.mark.xdist_group("spawns_workers")

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "pendulum_plugin"
CONFIG = EXAMPLE / "pendulum.yaml"
# the example's own config on a short horizon: 8 runs (2 DE variants and NSGA-II at 2 seeds, the
# oracle and nominal baselines once each) of 40 windows, a second or two each
SHORT = ["--set", "plant.t_final=0.5", "--set", "optimiser.G_max=3"]
RUNS = 8


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    """The folder the example package is installed into (nothing else sees it)."""
    return install_package(EXAMPLE, tmp_path_factory.mktemp("pendulum_install"))


@pytest.fixture(scope="module")
def installed(site):
    """The environment of a motorde that has the example package installed."""
    return with_path(site)


@pytest.fixture(scope="module")
def results(installed, tmp_path_factory):
    out = tmp_path_factory.mktemp("pendulum_results")
    proc = run_cli("run", CONFIG, *SHORT, "--out", out, "--jobs", "2", "--quiet", env=installed)
    assert proc.returncode == 0, proc.stderr
    assert f"{RUNS} run(s) executed" in proc.stderr
    return out


def test_not_installed_the_plant_is_unknown_in_one_line():
    proc = run_cli("validate", CONFIG)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr, proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1
    assert "plant.name" in proc.stderr and "'pendulum'" in proc.stderr


def test_jobs_2_runs_every_run_with_the_plugin_in_its_provenance(results):
    df = read_runs(results / "pendulum" / "runs.csv")
    assert len(df) == RUNS and df["run_key"].is_unique
    assert set(df["plugins"]) == {"pendulum_plugin=0.1.0"}
    assert sorted(df.groupby(["algorithm", "variant"]).size().items()) == [
        (("mde", "current-to-rand/1"), 2), (("mde", "rand/1/bin"), 2), (("nominal", "nominal"), 1),
        (("nsga2", "nsga2"), 2), (("oracle", "oracle"), 1)]
    assert np.isfinite(df["mean_abs_error"]).all() and not df["diverged"].astype(bool).any()
    # the tuned runs do evaluate candidates, and their two seeds differ
    tuned = df[df["algorithm"] != "oracle"]
    assert (tuned[tuned["algorithm"] != "nominal"]["n_evaluations"] > 0).all()
    mde = df[df["variant"] == "rand/1/bin"]["mean_abs_error"]
    assert mde.nunique() == 2


def test_a_dask_cluster_of_two_worker_processes_gives_the_same_runs(results, installed, site, tmp_path):
    with process_cluster(2, path=(site,)) as cluster:
        proc = run_cli("run", CONFIG, *SHORT, "--out", tmp_path, "--backend", "dask", "--scheduler",
                       cluster.scheduler_address, "--quiet", env=installed)
        assert proc.returncode == 0, proc.stderr
        assert f"{RUNS} run(s) executed" in proc.stderr
        assert len(cluster.scheduler.task_prefixes) > 0  # the runs went to the cluster's workers
    a = result_columns(read_runs(results / "pendulum" / "runs.csv")).sort_values("run_key", ignore_index=True)
    b = result_columns(read_runs(tmp_path / "pendulum" / "runs.csv")).sort_values("run_key", ignore_index=True)
    pd.testing.assert_frame_equal(b, a, check_exact=True)


def test_stats_reports_the_pendulum(results, installed, tmp_path):
    proc = run_cli("stats", results, "--out", tmp_path, env=installed)
    assert proc.returncode == 0, proc.stderr
    report = (tmp_path / "REPORT.md").read_text()
    html = (tmp_path / "index.html").read_text()
    for text in (report, html):
        assert "pendulum" in text and "current-to-rand/1" in text and "nsga2" in text
    summary = pd.read_csv(tmp_path / "tables" / "user_pendulum.csv")
    assert set(summary["variant"]) == {"rand/1/bin", "current-to-rand/1", "nsga2", "oracle", "nominal"}
    runs = read_runs(results / "pendulum" / "runs.csv")
    med = runs[runs["variant"] == "rand/1/bin"]["mean_abs_error"].median()
    assert summary.set_index("variant").loc["rand/1/bin", "median"] == pytest.approx(med, rel=1e-12)
    quality = pd.read_csv(tmp_path / "tables" / "data_quality.csv")
    assert set(quality["experiment"]) == {"pendulum"} and quality["runs"].sum() == RUNS
    # the plugin's own report section, with its table
    assert "## Pendulum parameter tracking" in report
    tracking = pd.read_csv(tmp_path / "tables" / "pendulum_tracking.csv")
    assert len(tracking) == 5 and (tracking.filter(like="error") >= 0).all().all()
    oracle = tracking.set_index("variant").loc["oracle"]
    assert oracle["|a1 error|"] == 0 and oracle["|a3 error|"] == 0  # the oracle applies the true values
    # the per-run arrays the family stores, drawn for one run of each variant, shown in both documents
    assert (tmp_path / "figures" / "pendulum_arrays.png").is_file()
    assert "figures/pendulum_arrays.png" in report and "pendulum_arrays" in html


def test_compare_ranks_the_variants(results, installed):
    proc = run_cli("compare", results, "--experiment", "pendulum", env=installed)
    assert proc.returncode == 0, proc.stderr
    for name in ("rand/1/bin", "current-to-rand/1", "nsga2", "oracle", "nominal", "Friedman"):
        assert name in proc.stdout, proc.stdout


def test_plot_draws_each_stored_array(results, installed, tmp_path):
    proc = run_cli("plot", results, "--experiment", "pendulum", "--variant", "rand/1/bin", "--seed", "0",
                   "--out", tmp_path, env=installed)
    assert proc.returncode == 0, proc.stderr
    npz = next((results / "pendulum" / "runs").glob("mde__rand-1-bin__s000__*.npz"))
    with np.load(npz) as arr:
        drawable = {k for k in arr.files if k != "t" and arr[k].ndim in (1, 2) and arr[k].shape[0] > 1}
    drawn = {p.stem[len(npz.stem) + 1:] for p in tmp_path.glob(f"{npz.stem}_*.png")}
    assert drawn == drawable
    assert {"x", "u", "r", "e", "p_applied", "p_true", "window_J1", "window_J2"} <= drawable
