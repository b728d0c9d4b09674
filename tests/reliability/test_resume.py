"""Kill a real `motorde run` mid-batch (SIGINT, SIGKILL) and resume it.

Checked every time: no finished run is lost (every json seen before the kill is still there and
loads, with its npz), runs.csv is never half-written (it always parses, also while the batch
runs), the re-run skips the finished runs and says how many, and the resumed batch's result
columns equal an uninterrupted batch's exactly. ``--force`` recomputes everything.
"""
from __future__ import annotations

import json
import os
import re
import shutil
import signal
import subprocess
import time

import numpy as np
import pandas as pd
import pytest

from reliability_helpers import MOTORDE, read_runs, result_columns, run_cli, small_raw, write_config

# starts two worker processes of its own: in one xdist group with the other modules that do, so
# that two of them never run at once on a 2-core machine (tests/conftest.py)
pytestmark = pytest.mark.xdist_group("spawns_workers")

N_SEEDS = 8
CYCLES = []  # (signal, jobs, finished before kill, skipped on resume) for the report


@pytest.fixture(scope="module")
def config(tmp_path_factory):
    d = tmp_path_factory.mktemp("resume")
    # Runs long enough (~0.2-0.5 s each on the numpy engine) that a signal sent after the
    # third finished run always lands mid-batch, even on an idle machine.
    return write_config(d / "resume.yaml", small_raw("resume", seeds=N_SEEDS, t_final=0.5, G_max=8, oracle=False))


@pytest.fixture(scope="module")
def reference_batch(config, tmp_path_factory):
    """The uninterrupted batch (in-process: same code path as the CLI, minus start-up time): its
    results folder and its result columns."""
    from motorde.runner.runner import run_experiment

    out = tmp_path_factory.mktemp("reference")
    run_experiment(config, out=str(out))
    df = read_runs(out / "resume" / "runs.csv")
    assert len(df) == N_SEEDS
    return out, result_columns(df)


@pytest.fixture(scope="module")
def reference(reference_batch):
    return reference_batch[1]


def _jsons(exp):
    return sorted((exp / "runs").glob("*.json"))


def _default_sigint() -> None:
    # A shell that runs the test suite in the background starts it with SIGINT ignored, and
    # Python then never turns SIGINT into KeyboardInterrupt; a user's Ctrl-C is what we test.
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def _start(config, out, jobs):
    return subprocess.Popen([MOTORDE, "run", str(config), "--out", str(out), "--quiet", "--jobs", str(jobs)],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True, start_new_session=True,
                            preexec_fn=_default_sigint)


def _kill_after(proc, exp, n_done, sig, group=False):
    """Wait until n_done runs are finished, then signal; meanwhile runs.csv must always parse."""
    deadline = time.monotonic() + 60
    csv_reads = 0
    while len(_jsons(exp)) < n_done:
        assert proc.poll() is None, "batch ended before it could be interrupted"
        assert time.monotonic() < deadline
        if (exp / "runs.csv").exists():
            pd.read_csv(exp / "runs.csv")  # raises on a half-written file
            csv_reads += 1
        time.sleep(0.01)
    seen = {p.name: p.read_text() for p in _jsons(exp)}
    if group:
        os.killpg(proc.pid, sig)
    else:
        proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    return seen, err


def _check_intact(exp, seen):
    now = {p.name: p for p in _jsons(exp)}
    for name, text in seen.items():
        assert name in now, f"finished run {name} lost"
        assert now[name].read_text() == text
    for p in now.values():
        json.loads(p.read_text())
        with np.load(p.with_suffix(".npz")) as z:
            assert "x" in z.files
    assert not [p for p in (exp / "runs").iterdir() if p.suffix == ".tmp" and not p.name.startswith(".")]
    if (exp / "runs.csv").exists():
        df = pd.read_csv(exp / "runs.csv")
        assert set(df["run_key"]) <= {json.loads(p.read_text())["run_key"] for p in now.values()}
    return len(now)


def _resume(config, out, n_finished, reference):
    proc = run_cli("run", config, "--out", out, "--quiet")
    assert proc.returncode == 0, proc.stderr
    m = re.search(r"(\d+) run\(s\) executed, (\d+) finished run\(s\) skipped", proc.stderr)
    assert m, proc.stderr
    assert int(m.group(2)) == n_finished and int(m.group(1)) == N_SEEDS - n_finished
    got = result_columns(read_runs(out / "resume" / "runs.csv"))
    pd.testing.assert_frame_equal(got, reference, check_exact=True)
    return int(m.group(2))


def test_sigint_mid_batch_then_resume(config, reference, tmp_path):
    proc = _start(config, tmp_path, jobs=1)
    seen, err = _kill_after(proc, tmp_path / "resume", 3, signal.SIGINT)
    assert proc.returncode == 130
    assert "Traceback" not in err and "interrupted" in err and "resume" in err
    n = _check_intact(tmp_path / "resume", seen)
    assert 3 <= n < N_SEEDS
    # SIGINT rebuilds runs.csv with exactly the finished runs before exiting
    assert len(pd.read_csv(tmp_path / "resume" / "runs.csv")) == n
    CYCLES.append(("SIGINT", 1, n, _resume(config, tmp_path, n, reference)))


def test_sigterm_parallel_batch_then_resume(config, reference, tmp_path):
    proc = _start(config, tmp_path, jobs=2)
    seen, err = _kill_after(proc, tmp_path / "resume", 2, signal.SIGTERM)
    assert proc.returncode == 130 and "Traceback" not in err
    n = _check_intact(tmp_path / "resume", seen)
    CYCLES.append(("SIGTERM", 2, n, _resume(config, tmp_path, n, reference)))


def test_sigkill_whole_parallel_batch_then_resume(config, reference, tmp_path):
    proc = _start(config, tmp_path, jobs=2)
    seen, _ = _kill_after(proc, tmp_path / "resume", 2, signal.SIGKILL, group=True)
    n = _check_intact(tmp_path / "resume", seen)
    CYCLES.append(("SIGKILL(group)", 2, n, _resume(config, tmp_path, n, reference)))


def test_repeated_kills_then_resume(config, reference, tmp_path):
    exp = tmp_path / "resume"
    target = 1
    for sig in (signal.SIGKILL, signal.SIGINT):
        proc = _start(config, tmp_path, jobs=1)
        seen, _ = _kill_after(proc, exp, target, sig)
        if sig == signal.SIGKILL:
            assert proc.returncode == -signal.SIGKILL
        target = _check_intact(exp, seen) + 1
        CYCLES.append((f"repeat-{sig.name}", 1, target - 1, None))
    _resume(config, tmp_path, target - 1, reference)


def test_force_recomputes_every_run(config, reference_batch, tmp_path):
    # a finished batch to force: a copy of the reference batch's folder rather than computing
    # the same 8 runs again
    folder, reference = reference_batch
    shutil.copytree(folder, tmp_path, dirs_exist_ok=True)
    before = {p.name: p.stat().st_mtime_ns for p in _jsons(tmp_path / "resume")}
    time.sleep(0.01)
    proc = run_cli("run", config, "--out", tmp_path, "--quiet", "--force")
    assert proc.returncode == 0
    assert f"{N_SEEDS} run(s) executed, 0 finished run(s) skipped" in proc.stderr
    after = {p.name: p.stat().st_mtime_ns for p in _jsons(tmp_path / "resume")}
    assert after.keys() == before.keys() and all(after[k] > before[k] for k in after)
    pd.testing.assert_frame_equal(result_columns(read_runs(tmp_path / "resume" / "runs.csv")), reference,
                                  check_exact=True)


def test_report_cycles():
    print("\nkill-and-resume cycles (signal, jobs, finished at kill, skipped on resume):")
    for c in CYCLES:
        print("  ", c)
