"""Result files get the mode the umask gives an ordinary file (mkstemp alone makes them 0600, so
other users of a shared results folder could not read them; issue 13, defect 5)."""
from __future__ import annotations

import os
import stat
import subprocess

import pytest

from tests.helpers import MOTORDE, small_raw, write_config


@pytest.mark.parametrize("umask, mode", [(0o022, 0o644), (0o002, 0o664)])
def test_files_follow_the_umask(tmp_path, umask, mode):
    cfg = write_config(tmp_path / "m.yaml", small_raw("modes", seeds=1, G_max=2))
    out = tmp_path / "r"
    proc = subprocess.run([MOTORDE, "run", str(cfg), "--out", str(out), "--quiet"], capture_output=True, text=True,
                          preexec_fn=lambda: os.umask(umask), timeout=120)
    assert proc.returncode == 0, proc.stderr
    files = [p for p in (out / "modes").rglob("*") if p.is_file() and p.name != ".lock"]
    assert {p.suffix for p in files} >= {".json", ".npz", ".csv", ".yaml"}
    for p in files:
        assert stat.S_IMODE(p.stat().st_mode) == mode, (p, oct(p.stat().st_mode))
