"""`motorde run` removes the lock and temp files a crashed process left (no process holds them)
and leaves a lock another process holds (issue 13, defect 5)."""
from __future__ import annotations

import fcntl
import os

from tests.helpers import run_cli, small_raw, write_config


def test_stale_locks_and_temps_removed_held_lock_kept(tmp_path):
    cfg = write_config(tmp_path / "l.yaml", small_raw("locks", seeds=2, G_max=2, oracle=False))
    out = tmp_path / "r"
    assert run_cli("run", cfg, "--out", out, "--quiet").returncode == 0
    runs = out / "locks" / "runs"
    finished = sorted(runs.glob("*.json"))[0].stem
    stale = [runs / f"{finished}.lock", runs / "mde__current-to-rand-1__s007__0123456789ab.lock",
             runs / f".{finished}.json.x1y2z3.tmp", runs / f".{finished}.npz.a1b2c3.tmp", out / "locks" / ".runs.csv.q1.tmp"]
    for p in stale:
        p.write_bytes(b"left by a SIGKILLed process")
    held = runs / "held-by-someone.lock"
    fd = os.open(held, os.O_RDWR | os.O_CREAT, 0o644)
    fcntl.flock(fd, fcntl.LOCK_EX)
    try:
        res = run_cli("run", cfg, "--out", out, "--quiet")
        assert res.returncode == 0 and "2 finished run(s) skipped" in res.stderr, res.stderr
        assert [p for p in stale if p.exists()] == []
        assert held.exists()
    finally:
        os.close(fd)
