"""Two `motorde run` processes on the same results folder: per-run claims (flock) mean each run
is computed exactly once, every file stays whole, and runs.csv ends complete."""
from __future__ import annotations

import json
import re
import subprocess

import numpy as np
import pandas as pd
import pytest

from tests.helpers import MOTORDE, read_runs, small_raw, write_config

# starts two `motorde run` processes: in one xdist group with the other modules that start two
# processes of their own, so that two of them never run at once on a 2-core machine (tests/conftest.py)
pytestmark = pytest.mark.xdist_group("spawns_workers")

N_SEEDS = 6


def _executed(stderr: str) -> tuple[int, int]:
    m = re.search(r"(\d+) run\(s\) executed, (\d+) finished run\(s\) skipped", stderr)
    assert m, stderr
    return int(m.group(1)), int(m.group(2))


def test_two_processes_share_a_results_folder(tmp_path):
    # ~0.3 s per run, so the two batches overlap even when one process starts a second later
    cfg = write_config(tmp_path / "shared.yaml", small_raw("shared", seeds=N_SEEDS, t_final=0.5, G_max=12, oracle=False))
    out = tmp_path / "results"
    procs = [subprocess.Popen([MOTORDE, "run", str(cfg), "--out", str(out), "--quiet"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True) for _ in range(2)]
    errs = [p.communicate(timeout=120)[1] for p in procs]
    assert [p.returncode for p in procs] == [0, 0], errs
    counts = [_executed(e) for e in errs]
    # exactly once in total: without claims both processes would compute the overlapping runs
    assert sum(c[0] for c in counts) == N_SEEDS, counts
    assert all(c[0] >= 1 for c in counts), ("the two batches did not overlap", counts)
    exp = out / "shared"
    runs = sorted((exp / "runs").glob("*.json"))
    assert len(runs) == N_SEEDS
    keys = set()
    for p in runs:
        row = json.loads(p.read_text())
        keys.add(row["run_key"])
        with np.load(p.with_suffix(".npz")) as z:
            assert z["x"].shape[1] == 3
    df = read_runs(exp / "runs.csv")
    assert len(df) == N_SEEDS and set(df["run_key"]) == keys and sorted(df["seed"]) == list(range(N_SEEDS))
    leftovers = [p.name for p in (exp / "runs").iterdir() if p.suffix in (".tmp", ".lock")]
    assert not leftovers, leftovers


def test_claims_skip_a_run_held_by_another_process(tmp_path):
    """A run whose lock is held elsewhere is deferred, then computed once the holder lets go."""
    import fcntl
    import os
    import threading
    import time

    from motorde.runner.runner import expand, prepare
    from motorde.runner.store import Claims

    raw = small_raw("held", seeds=2, oracle=False)
    cfg = prepare(raw, out=str(tmp_path))
    spec = expand(cfg)[0]
    lock = tmp_path / "held" / "runs" / f"{spec.run_id}.lock"
    lock.parent.mkdir(parents=True)
    fd = os.open(lock, os.O_RDWR | os.O_CREAT)
    fcntl.flock(fd, fcntl.LOCK_EX)
    assert Claims(force=False).acquire(tmp_path / "held", spec, block=False) == "busy"
    from motorde.runner.runner import run_experiment

    threading.Timer(0.5, lambda: (fcntl.flock(fd, fcntl.LOCK_UN), os.close(fd))).start()
    t0 = time.monotonic()
    report = run_experiment(raw, out=str(tmp_path))
    assert report.executed == 2 and len(report.frame) == 2
    assert time.monotonic() - t0 >= 0.4  # it waited for the holder instead of computing twice
    pd.testing.assert_series_equal(report.frame["seed"], pd.Series([0, 1], name="seed"))
