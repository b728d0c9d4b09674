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

from tests.helpers import MOTORDE, read_runs, result_columns, run_cli, small_raw, write_config

# starts two worker processes of its own: in one xdist group with the other modules that do, so
# that two of them never run at once on a 2-core machine (tests/conftest.py)
pytestmark = pytest.mark.xdist_group("spawns_workers")

N_SEEDS = 6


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


def _report(cycle: tuple) -> None:
    """One kill-and-resume cycle for the log (visible with -s): (signal, jobs, finished at kill,
    skipped on resume)."""
    print(f"\nkill-and-resume cycle {cycle}")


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
    _report(("SIGINT", 1, n, _resume(config, tmp_path, n, reference)))


def test_sigterm_parallel_batch_then_resume(config, reference, tmp_path):
    proc = _start(config, tmp_path, jobs=2)
    seen, err = _kill_after(proc, tmp_path / "resume", 2, signal.SIGTERM)
    assert proc.returncode == 143 and "Traceback" not in err  # 128 + SIGTERM, as a shell reports it
    n = _check_intact(tmp_path / "resume", seen)
    _report(("SIGTERM", 2, n, _resume(config, tmp_path, n, reference)))


def test_sigkill_whole_parallel_batch_then_resume(config, reference, tmp_path):
    proc = _start(config, tmp_path, jobs=2)
    seen, _ = _kill_after(proc, tmp_path / "resume", 2, signal.SIGKILL, group=True)
    n = _check_intact(tmp_path / "resume", seen)
    _report(("SIGKILL(group)", 2, n, _resume(config, tmp_path, n, reference)))


def test_repeated_kills_then_resume(config, reference, tmp_path):
    exp = tmp_path / "resume"
    target = 1
    for sig in (signal.SIGKILL, signal.SIGINT):
        proc = _start(config, tmp_path, jobs=1)
        seen, _ = _kill_after(proc, exp, target, sig)
        if sig == signal.SIGKILL:
            assert proc.returncode == -signal.SIGKILL
        target = _check_intact(exp, seen) + 1
        _report((f"repeat-{sig.name}", 1, target - 1, None))
    _resume(config, tmp_path, target - 1, reference)


@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_at_jobs_1_is_handled_outside_the_kernel(tmp_path, sig, code):
    """With --jobs 1 the runs execute in the process that gets the signal, mostly inside a numba
    kernel: raising KeyboardInterrupt there came out as a SystemError (exit 1, runs.csv stale).
    The signal is now noted, the run finishes and is stored, and the batch stops before the next:
    exit 128 + signal, the resume line, and a runs.csv of every stored run."""
    # the default (numba) engine; 40 runs of ~0.1-0.2 s each (most of it in the kernel), so the
    # signal sent after the second run lands while the batch is still going on any machine
    cfg = write_config(tmp_path / "numba.yaml", {
        "experiment": "sig", "seeds": 40, "plant": {"t_final": 1.5}, "optimiser": {"G_max": 20},
        "algorithms": [{"name": "mde", "variants": [{"name": "current-to-rand/1", "F": 0.5, "K": 0.4}]}]})
    exp = tmp_path / "out" / "sig"
    proc = _start(cfg, tmp_path / "out", jobs=1)
    deadline = time.monotonic() + 60
    while len(_jsons(exp)) < 2 if (exp / "runs").is_dir() else True:
        assert proc.poll() is None and time.monotonic() < deadline
        time.sleep(0.005)
    time.sleep(0.15)  # inside the third run (most of which is kernel time)
    seen = len(_jsons(exp))
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == code and "Traceback" not in err and "SystemError" not in err, err
    assert "Run the same command again to resume" in err, err
    n = len(_jsons(exp))
    # the run in flight is finished and kept (on a loaded machine one more may end before the signal lands)
    assert seen <= n <= seen + 2 and n < 40 and f"{n} run(s) finished in this batch and kept" in err, err
    assert sorted(pd.read_csv(exp / "runs.csv")["run_key"]) == sorted(json.loads(p.read_text())["run_key"]
                                                                      for p in _jsons(exp))


def test_the_run_in_flight_is_stored_before_the_batch_stops(tmp_path, monkeypatch):
    """In-process (--jobs 1): a signal that arrives during a run stops the batch after that run
    is stored, never inside it (the check is between runs)."""
    from motorde.runner import runner

    real, calls = runner.compute_run, []

    def compute_and_signal(*args):
        calls.append(args[1].seed)
        if len(calls) == 2:
            os.kill(os.getpid(), signal.SIGINT)  # mid-run, as a user's Ctrl-C
            time.sleep(0.05)                      # the handler runs here, in the middle of the run
        return real(*args)

    monkeypatch.setattr(runner, "compute_run", compute_and_signal)
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)  # xdist workers may ignore it
    try:
        with pytest.raises(runner.BatchInterrupted) as exc:
            runner.run_experiment(small_raw("flight", seeds=4, G_max=2, oracle=False), out=str(tmp_path))
    finally:
        signal.signal(signal.SIGINT, previous)
    report = exc.value.report
    assert calls == [0, 1] and report.executed == 2 and exc.value.exit_code == 130
    assert len(_jsons(tmp_path / "flight")) == 2 and len(pd.read_csv(tmp_path / "flight" / "runs.csv")) == 2


def test_force_recomputes_every_run(config, reference_batch, tmp_path):
    # a finished batch to force: a copy of the reference batch's folder rather than computing
    # the same runs again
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
