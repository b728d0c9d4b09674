"""After SIGKILL of `motorde run` (the parent alone, as an OOM killer does), its loky workers stop
computing within a few seconds instead of living on as orphans (issue 13, defect 5)."""
from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from tests.helpers import MOTORDE, small_raw, write_config

# starts two worker processes of its own: in one xdist group with the other modules that do, so
# that two of them never run at once on a 2-core machine (tests/conftest.py)
pytestmark = pytest.mark.xdist_group("spawns_workers")


def _children(pid: int) -> list[int]:
    kids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        if int(fields[1]) == pid:
            kids.append(int(stat.parent.name))
    return kids


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state not in ("Z", "X")  # a zombie computes nothing (this container's init may not reap)


def _worker_cmdline(pid: int) -> str:
    try:
        return Path(f"/proc/{pid}/cmdline").read_bytes().replace(b"\0", b" ").decode()
    except OSError:
        return ""


def test_workers_exit_when_the_parent_is_killed(tmp_path):
    # runs of a few seconds each, so the workers are mid-run when the parent dies
    cfg = write_config(tmp_path / "o.yaml", small_raw("orphans", seeds=4, t_final=3.0, G_max=40, oracle=False))
    proc = subprocess.Popen([MOTORDE, "run", str(cfg), "--out", str(tmp_path / "r"), "--jobs", "2", "--quiet"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    workers: list[int] = []
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and len(workers) < 2:
            workers = [k for k in _children(proc.pid) if "popen_loky_posix" in _worker_cmdline(k)]
            time.sleep(0.2)
        assert len(workers) == 2, "the loky workers did not start"
        time.sleep(1.0)  # let them pick up their first runs
        os.kill(proc.pid, signal.SIGKILL)
        proc.wait(timeout=10)
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline and any(_alive(w) for w in workers):
            time.sleep(0.2)
        assert not [w for w in workers if _alive(w)], "orphan workers still computing"
    finally:
        for k in workers + _children(proc.pid):
            if _alive(k):
                os.kill(k, signal.SIGKILL)
