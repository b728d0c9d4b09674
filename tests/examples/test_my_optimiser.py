"""examples/my_optimiser.py, a single-file optimiser plugin, as a user runs it: named with ``--plugin``
at ``--jobs 2`` and on a Dask cluster of two worker processes (which get the file from the client),
then ``motorde stats``, ``compare`` and ``plot`` on its runs."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from tests.helpers import process_cluster, read_runs, result_columns, run_cli

pytest.importorskip("distributed")

# loky and Dask worker processes of their own: with the other modules that start workers, one at a time
pytestmark = pytest.mark.xdist_group("spawns_workers")

ROOT = Path(__file__).resolve().parents[2]
PLUGIN = ROOT / "examples" / "my_optimiser.py"
CONFIG = ROOT / "examples" / "my_optimiser.yaml"
# the example's config on a shorter horizon: MDE rand/1/bin and gauss_search at 2 seeds, the oracle once
SHORT = ["--set", "plant.t_final=0.25", "--set", "optimiser.G_max=4"]
RUNS = 5


def _without_plugins_key(tmp_path: Path) -> Path:
    """The example's config without its ``plugins:`` line, so that only ``--plugin`` names the file."""
    import yaml

    raw = yaml.safe_load(CONFIG.read_text())
    raw.pop("plugins")
    raw["base"] = str(ROOT / "configs" / "exp1.yaml")
    path = tmp_path / "my_optimiser.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def config(tmp_path_factory):
    return _without_plugins_key(tmp_path_factory.mktemp("my_optimiser_config"))


@pytest.fixture(scope="module")
def results(config, tmp_path_factory):
    out = tmp_path_factory.mktemp("my_optimiser_results")
    proc = run_cli("run", config, *SHORT, "--plugin", PLUGIN, "--out", out, "--jobs", "2", "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert f"{RUNS} run(s) executed" in proc.stderr
    return out


def test_without_the_plugin_the_algorithm_is_refused_in_one_line(config):
    proc = run_cli("validate", config)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert len(proc.stderr.strip().splitlines()) == 1 and "gauss_search" in proc.stderr


def test_the_shipped_config_names_the_file_itself():
    proc = run_cli("validate", CONFIG)  # plugins: [my_optimiser.py], beside the config
    assert proc.returncode == 0, proc.stderr


def test_jobs_2_runs_it_with_its_version_in_the_run_keys(results):
    df = read_runs(results / "my_optimiser" / "runs.csv")
    assert len(df) == RUNS and df["run_key"].is_unique
    # a plugin the command names counts for every run of the batch (its import may change anything)
    assert set(df["plugins"]) == {"my_optimiser=1.0"}
    mine = df[df["algorithm"] == "gauss_search"]
    assert len(mine) == 2
    assert (mine["n_evaluations"] > 0).all() and np.isfinite(mine["mean_abs_error"]).all()
    assert mine["mean_abs_error"].nunique() == 2  # seeded: its two seeds search differently


def test_a_dask_cluster_of_two_worker_processes_gives_the_same_runs(results, config, tmp_path):
    with process_cluster(2) as cluster:
        proc = run_cli("run", config, *SHORT, "--plugin", PLUGIN, "--out", tmp_path, "--backend", "dask",
                       "--scheduler", cluster.scheduler_address, "--quiet")
        assert proc.returncode == 0, proc.stderr
        assert f"{RUNS} run(s) executed" in proc.stderr
        assert len(cluster.scheduler.task_prefixes) > 0
    a = result_columns(read_runs(results / "my_optimiser" / "runs.csv")).sort_values("run_key", ignore_index=True)
    b = result_columns(read_runs(tmp_path / "my_optimiser" / "runs.csv")).sort_values("run_key", ignore_index=True)
    pd.testing.assert_frame_equal(b, a, check_exact=True)


def test_stats_compare_and_plot(results, tmp_path):
    stats = run_cli("stats", results, "--out", tmp_path / "report")
    assert stats.returncode == 0, stats.stderr
    summary = pd.read_csv(tmp_path / "report" / "tables" / "user_my_optimiser.csv")
    assert set(summary["algorithm"]) == {"mde", "gauss_search", "oracle"}
    assert "gauss_search" in (tmp_path / "report" / "index.html").read_text()
    cmp = run_cli("compare", results, "--experiment", "my_optimiser", "--plugin", PLUGIN)
    assert cmp.returncode == 0, cmp.stderr
    assert "rand/1/bin vs gauss_search" in cmp.stdout, cmp.stdout
    plot = run_cli("plot", results, "--experiment", "my_optimiser", "--variant", "gauss_search", "--seed", "1",
                   "--out", tmp_path / "plots")
    assert plot.returncode == 0, plot.stderr
    names = {p.stem.rsplit("_", 1)[-1] for p in (tmp_path / "plots").glob("gauss_search__*__s001__*.png")}
    assert {"velocity", "control", "error", "parameters", "windows"} <= names, names
