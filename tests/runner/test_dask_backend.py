"""`motorde run --backend dask --scheduler ADDRESS` on a LocalCluster gives the --jobs 1 results."""
from __future__ import annotations

import pandas as pd
import pytest

from tests.helpers import read_runs, result_columns, run_cli, small_raw, write_config

distributed = pytest.importorskip("distributed")

RAW = small_raw("dsk", seeds=3, G_max=8)


@pytest.fixture(scope="module")
def cluster():
    from distributed import LocalCluster

    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp://",
                      host="127.0.0.1", dashboard_address=None) as c:
        yield c


def test_dask_batch_equals_jobs_1(cluster, tmp_path):
    cfg = write_config(tmp_path / "dsk.yaml", RAW)
    ref = run_cli("run", cfg, "--out", tmp_path / "serial", "--jobs", "1", "--quiet")
    assert ref.returncode == 0, ref.stderr
    before = len(cluster.scheduler.task_prefixes)
    proc = run_cli("run", cfg, "--out", tmp_path / "dask", "--backend", "dask", "--scheduler",
                   cluster.scheduler_address, "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert "4 run(s) executed" in proc.stderr
    assert len(cluster.scheduler.task_prefixes) > before  # the runs really went to the cluster
    a = result_columns(read_runs(tmp_path / "serial" / "dsk" / "runs.csv"))
    b = result_columns(read_runs(tmp_path / "dask" / "dsk" / "runs.csv"))
    pd.testing.assert_frame_equal(b, a, check_exact=True)


def test_dask_from_config_keys(cluster, tmp_path):
    cfg = write_config(tmp_path / "dsk.yaml", {**RAW, "backend": "dask", "scheduler": cluster.scheduler_address,
                                                "seeds": 1})
    proc = run_cli("run", cfg, "--out", tmp_path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert len(read_runs(tmp_path / "dsk" / "runs.csv")) == 2


def test_dask_without_scheduler_is_a_config_error(tmp_path):
    cfg = write_config(tmp_path / "dsk.yaml", RAW)
    proc = run_cli("run", cfg, "--out", tmp_path / "res", "--backend", "dask", "--quiet")
    assert proc.returncode == 2 and "scheduler" in proc.stderr and "Traceback" not in proc.stderr
    assert not (tmp_path / "res").exists()
