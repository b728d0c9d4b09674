"""The reading study on the Dask backend gives the design rows of a --jobs 1 study."""
from __future__ import annotations

import pandas as pd
import pytest

from motorde_cli.readings_cmd import run_study
from tests.helpers import tiny_study

distributed = pytest.importorskip("distributed")


def test_dask_study_equals_serial(tmp_path):
    from distributed import LocalCluster

    serial = tiny_study(tmp_path / "serial", seeds=1)
    run_study(serial, jobs=1, until="screening", say=lambda m: None)
    dask = tiny_study(tmp_path / "dask", seeds=1)
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, protocol="tcp://", host="127.0.0.1",
                      dashboard_address=":0") as cluster:
        before = len(cluster.scheduler.task_prefixes)
        run_study(dask, backend="dask", scheduler=cluster.scheduler_address, until="screening", say=lambda m: None)
        assert len(cluster.scheduler.task_prefixes) > before   # the runs went to the cluster
    a = pd.read_csv(tmp_path / "serial" / "readings" / "design.csv")
    b = pd.read_csv(tmp_path / "dask" / "readings" / "design.csv")
    pd.testing.assert_frame_equal(b, a, check_exact=True)
