"""SIGKILL inside a batch, 20 times in a row: after every kill each stored json has a whole npz and
runs.csv is whole; the batch then resumes to exactly the uninterrupted result, and leaves no
temp or lock file behind (issue 13, fault-injection suite).

Where each kill lands is chosen, not left to the scheduler: the child kills itself inside its
n-th write (after the temp file is written, before its os.replace), for n drawn over every write
the whole batch makes, so every kill lands inside a write whatever the machine's speed (issue
20); and once, before its first write.
"""
from __future__ import annotations

import os
import shutil
import signal

import numpy as np

from tests.helpers import read_runs, result_columns, small_raw

# the compiled engine (loaded once by the parent, inherited by every fork): the batches cost their
# writes, not their arithmetic
RAW = small_raw("kill", seeds=8, G_max=4, oracle=False, optimiser={"engine": "numba"})
KILLS = 20


def _batch_in_child(out: str, kill_at_write: int) -> int:
    """Fork a batch into ``out`` that SIGKILLs itself inside its ``kill_at_write``-th write (0: just
    before its first one)."""
    pid = os.fork()
    if pid == 0:  # the child: a batch that is killed; never returns into pytest
        code = 0
        try:
            from motorde.runner import store
            from motorde.runner.runner import run_experiment

            real, writes = store.os.fsync, [0]

            def fsync_then_maybe_die(fd):  # between a temp file's write and its os.replace
                if writes[0] == kill_at_write:
                    os.kill(os.getpid(), signal.SIGKILL)
                writes[0] += 1
                real(fd)

            store.os.fsync = fsync_then_maybe_die
            if kill_at_write == 0:
                os.kill(os.getpid(), signal.SIGKILL)
            run_experiment(RAW, out=out)
        except BaseException:  # noqa: BLE001 - the exit code tells the parent
            code = 1
        os._exit(code)
    return pid


def _writes_of_a_batch(out: str) -> int:
    """How many atomic writes one uninterrupted batch makes (counted in a child, like the kills)."""
    r, w = os.pipe()
    pid = os.fork()
    if pid == 0:
        os.close(r)
        from motorde.runner import store
        from motorde.runner.runner import run_experiment

        real, writes = store.os.fsync, [0]

        def counting(fd):
            writes[0] += 1
            real(fd)

        store.os.fsync = counting
        run_experiment(RAW, out=out)
        os.write(w, str(writes[0]).encode())
        os._exit(0)
    os.close(w)
    n = int(os.read(r, 64) or b"0")
    os.close(r)
    os.waitpid(pid, 0)
    return n


def test_twenty_sigkills_then_identical_resume(tmp_path):
    from motorde.runner.runner import run_experiment
    from motorde.runner.store import damage, read_runs_csv

    ref = tmp_path / "ref"
    run_experiment(RAW, out=str(ref))
    want = result_columns(read_runs(ref / "kill" / "runs.csv"))
    total = _writes_of_a_batch(str(tmp_path / "count"))
    assert total >= 2 * 8, "fewer writes than runs: the harness cannot reach them"
    out = tmp_path / "killed"
    exp = out / "kill"
    rng = np.random.default_rng(20261215)
    kills = tries = 0
    while kills < KILLS and tries < 4 * KILLS:
        tries += 1
        # a point over a whole batch's writes (0: before the first); a resumed batch makes fewer,
        # so a point past its end lets it finish: the folder then starts over, so that kills keep
        # landing at every stage (first runs, last runs, runs.csv rebuilds)
        point = 0 if tries == 1 else int(rng.integers(1, total))
        pid = _batch_in_child(str(out), point)
        _, status = os.waitpid(pid, 0)
        for j in (exp / "runs").glob("*.json") if (exp / "runs").is_dir() else []:
            assert damage(j, j.with_suffix(".npz")) is None, (tries, j)
        if (exp / "runs.csv").exists():
            assert read_runs_csv(exp / "runs.csv")[1] is None, tries
        if os.WIFSIGNALED(status):
            assert os.WTERMSIG(status) == signal.SIGKILL
            kills += 1
            # killed between a temp file's write and its os.replace (except the one before any write)
            assert point == 0 or list(exp.rglob(".*.tmp")), (tries, point)
        else:
            assert os.WEXITSTATUS(status) == 0, (tries, point)
            assert result_columns(read_runs(exp / "runs.csv")).equals(want)
            shutil.rmtree(out)
    print(f"\n{kills} kills in {tries} batches, {total} writes per batch")
    assert kills == KILLS, f"only {kills} kills in {tries} batches"
    report = run_experiment(RAW, out=str(out))
    assert not report.warnings  # no damaged run was ever stored
    assert result_columns(read_runs(exp / "runs.csv")).equals(want)
    assert not list(exp.rglob("*.tmp")) and not list((exp / "runs").glob("*.lock"))
