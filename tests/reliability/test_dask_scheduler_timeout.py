"""A wrong Dask scheduler address fails within the documented scheduler_timeout (default 5 s) with
one line and nothing written, instead of distributed's 20-30 s wait (issue 13, defect 5)."""
from __future__ import annotations

import socket
import time

import pytest

from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import small_raw, write_config

pytest.importorskip("distributed")


def _closed_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]  # free once closed: nothing listens there


def test_default_wait_is_5_seconds_and_not_in_run_keys():
    from motorde.runner.config import resolve_config
    from motorde.runner.runner import expand

    raw = small_raw("dask", backend="dask", scheduler="tcp://127.0.0.1:8786")
    assert resolve_config(raw)["scheduler_timeout"] == 5.0
    other = {**raw, "scheduler_timeout": 60}
    assert [s.key for s in expand(resolve_config(raw))] == [s.key for s in expand(resolve_config(other))]


def test_unreachable_scheduler_one_line(tmp_path):
    raw = small_raw("dask", seeds=1, backend="dask", scheduler=f"tcp://127.0.0.1:{_closed_port()}")
    raw["scheduler_timeout"] = 1.0
    cfg = write_config(tmp_path / "d.yaml", raw)
    res = CliRunner().invoke(app, ["run", str(cfg), "--out", str(tmp_path / "r"), "--quiet"])
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error:"), res.output
    line = lines[0]
    assert "cannot connect to" in line and "within 1 s (scheduler_timeout" in line
    assert not (tmp_path / "r").exists()


def test_the_wait_is_bounded_by_the_option():
    """Timed in-process, after the imports: the connection attempt alone (distributed's own default
    waited 20 s and more)."""
    import distributed  # noqa: F401 - imported before the clock starts

    from motorde.core.errors import UserError
    from motorde.runner.config import resolve_config
    from motorde.runner.parallel import backend_session

    cfg = resolve_config(small_raw("dask", backend="dask", scheduler=f"tcp://127.0.0.1:{_closed_port()}",
                                   scheduler_timeout=1.0))
    t0 = time.monotonic()
    with pytest.raises(UserError, match="within 1 s"):
        with backend_session(cfg):
            pass
    assert time.monotonic() - t0 < 1.0 + 4.0
