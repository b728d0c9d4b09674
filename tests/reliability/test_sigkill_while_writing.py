"""SIGKILL at a random point of a batch, 20 times in a row, with writes slowed so that many kills
land inside a run's npz/json write: after every kill each stored json has a whole npz and
runs.csv is whole; the batch then resumes to exactly the uninterrupted result, and leaves no
temp or lock file behind (issue 13, fault-injection suite)."""
from __future__ import annotations

import os
import signal
import time

import numpy as np
import pytest

from reliability_helpers import read_runs, result_columns, small_raw

RAW = small_raw("kill", seeds=8, G_max=4, oracle=False)
KILLS = 20


def _batch_in_child(out: str, slow_writes: bool) -> int:
    pid = os.fork()
    if pid == 0:  # the child: a batch that is killed; never returns into pytest
        code = 0
        try:
            from motorde.experiments import store
            from motorde.experiments.runner import run_experiment

            if slow_writes:
                real = store.os.fsync

                def slow_fsync(fd):  # widen the window between a write and its os.replace
                    time.sleep(0.05)
                    real(fd)

                store.os.fsync = slow_fsync
            run_experiment(RAW, out=out)
        except BaseException:  # noqa: BLE001 - the exit code tells the parent
            code = 1
        os._exit(code)
    return pid


def test_twenty_sigkills_then_identical_resume(tmp_path):
    from motorde.experiments.runner import run_experiment
    from motorde.experiments.store import damage, read_runs_csv

    ref = tmp_path / "ref"
    run_experiment(RAW, out=str(ref))
    want = result_columns(read_runs(ref / "kill" / "runs.csv"))
    out = tmp_path / "killed"
    exp = out / "kill"
    rng = np.random.default_rng(20261215)
    finished_early = mid_write = 0
    for k in range(KILLS):
        pid = _batch_in_child(str(out), slow_writes=True)
        time.sleep(float(rng.uniform(0.02, 0.6)))
        os.kill(pid, signal.SIGKILL)
        _, status = os.waitpid(pid, 0)
        finished_early += os.WIFEXITED(status)
        mid_write += bool(list(exp.rglob(".*.tmp")))  # killed between a write and its replace
        for j in (exp / "runs").glob("*.json") if (exp / "runs").is_dir() else []:
            assert damage(j, j.with_suffix(".npz")) is None, (k, j)
        if (exp / "runs.csv").exists():
            assert read_runs_csv(exp / "runs.csv")[1] is None, k
    assert finished_early < KILLS // 2, "the kills came too late to interrupt anything"
    assert mid_write >= 1, "no kill landed inside a write: the harness tests nothing"
    print(f"\n{KILLS} SIGKILLs: {mid_write} inside a write, {finished_early} after the batch ended")
    report = run_experiment(RAW, out=str(out))
    assert not report.warnings  # no damaged run was ever stored
    assert result_columns(read_runs(exp / "runs.csv")).equals(want)
    assert not list(exp.rglob("*.tmp")) and not list((exp / "runs").glob("*.lock"))
