"""A config that cannot be read (mode 000, a symlink loop) gets one line saying why, and the files
after it on the `validate` command line are still checked (issue 13, defect 5)."""
from __future__ import annotations

import os

from tests.helpers import run_cli_without_root_powers, small_raw, write_config


def test_each_unreadable_file_named_and_later_files_checked(tmp_path):
    locked = write_config(tmp_path / "locked.yaml", small_raw("locked"))
    os.chmod(locked, 0)
    loop_a, loop_b = tmp_path / "loop-a.yaml", tmp_path / "loop-b.yaml"
    loop_a.symlink_to(loop_b)
    loop_b.symlink_to(loop_a)
    good = write_config(tmp_path / "good.yaml", small_raw("good"))
    os.chmod(tmp_path, 0o755)
    proc = run_cli_without_root_powers("validate", locked, loop_a, good)
    text = proc.stdout + proc.stderr
    assert proc.returncode == 2 and "Traceback" not in text and "Usage" not in text, text
    errors = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert errors == [f"error: {locked}: config {locked}: permission denied (not readable)",
                      f"error: {loop_a}: config {loop_a}: a symbolic link loop"], text
    assert [ln for ln in proc.stdout.splitlines() if ln.strip()] == [f"{good}: ok (dc_motor, 3 runs)"], text


def test_run_on_an_unreadable_config(tmp_path):
    locked = write_config(tmp_path / "locked.yaml", small_raw("locked"))
    os.chmod(locked, 0)
    os.chmod(tmp_path, 0o755)
    proc = run_cli_without_root_powers("run", locked, "--out", tmp_path / "r", "--quiet")
    text = proc.stdout + proc.stderr
    assert proc.returncode == 2 and text.strip() == f"error: config {locked}: permission denied (not readable)", text
    assert not (tmp_path / "r").exists()
