"""A wrong Dask scheduler address fails within the documented scheduler_timeout (default 5 s) with
one line and nothing written, instead of distributed's 20-30 s wait (issue 13, defect 5)."""
from __future__ import annotations

import socket
import time

import pytest

from reliability_helpers import one_error_line, run_cli, small_raw, write_config

pytest.importorskip("distributed")


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]  # free once closed: nothing listens there


@pytest.mark.parametrize("timeout", [None, 1.0])
def test_unreachable_scheduler(tmp_path, timeout):
    raw = small_raw("dask", seeds=1, backend="dask", scheduler=f"tcp://127.0.0.1:{_closed_port()}")
    if timeout is not None:
        raw["scheduler_timeout"] = timeout
    cfg = write_config(tmp_path / "d.yaml", raw)
    t0 = time.monotonic()
    line = one_error_line(run_cli("run", cfg, "--out", tmp_path / "r", "--quiet", timeout=60))
    waited = time.monotonic() - t0
    limit = 5.0 if timeout is None else timeout
    assert f"within {limit:g} s (scheduler_timeout" in line
    # the wait is bounded by the option (+ start-up and import time), far below the old 20 s
    assert waited < limit + 12, waited
    assert not (tmp_path / "r").exists()
