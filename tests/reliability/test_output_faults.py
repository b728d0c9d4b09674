"""Output-folder faults (issue 13, defect 3): one line, exit 2, nothing lost, even with nothing to
compute; after a full disk is freed the resumed batch equals an uninterrupted one exactly."""
from __future__ import annotations

import hashlib
import os
import shutil
import subprocess
from pathlib import Path

import pytest
from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import (mount, one_error_line, read_runs, result_columns, run_cli,
                                 run_cli_without_root_powers, small_raw, umount, write_config)

# every test makes its own folders and mounts under its tmp_path
pytestmark = pytest.mark.spread

runner = CliRunner()
FULL_DISK_RAW = small_raw("full", seeds=6, t_final=0.5, G_max=3, oracle=False)  # ~22 KB per run


def _snapshot(folder: Path) -> dict[str, str]:
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest()
            for p in sorted(folder.rglob("*")) if p.is_file()}


def _invoke_one_line(*args) -> str:
    res = runner.invoke(app, [*map(str, args), "--quiet"])
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error:"), res.output
    return lines[0]


@pytest.fixture
def cfg(tmp_path):
    return write_config(tmp_path / "c.yaml", small_raw("of", seeds=1, oracle=False, G_max=2))


def test_out_is_a_file(tmp_path, cfg):
    f = tmp_path / "file"
    f.write_text("keep me")
    assert "is a file, not a folder" in _invoke_one_line("run", cfg, "--out", f)
    assert "is a file, not a folder" in _invoke_one_line("run", cfg, "--out", f / "below")
    assert f.read_text() == "keep me"


@pytest.mark.parametrize("entry, make", [
    ("", "file"),                   # <out>/<experiment> is a file
    ("runs", "file"),
    ("runs.csv", "dir"),
    ("runs.parquet", "dir"),        # used to pass this check, then stop the batch at its first rebuild
    ("resolved_config.yaml", "dir"),
])
def test_entries_of_the_wrong_type(tmp_path, cfg, entry, make):
    out = tmp_path / "results"
    target = out / "of" / entry if entry else out / "of"
    target.parent.mkdir(parents=True, exist_ok=True)
    if make == "file":
        target.write_text("x")
    else:
        target.mkdir()
    before = _snapshot(out)
    line = _invoke_one_line("run", cfg, "--out", out)
    assert "output folder" in line
    assert _snapshot(out) == before


@pytest.fixture
def mnt(tmp_path):
    target = tmp_path / "mnt"
    yield target
    umount(target)


def test_read_only_folder_with_nothing_to_compute(tmp_path, cfg, mnt):
    """Finished runs in a folder that became read-only (a tmpfs remounted ro; chmod does not stop
    root): `run` used to crash rewriting runs.csv."""
    mount(mnt, "-t", "tmpfs", "-o", "size=2m", "tmpfs")
    assert run_cli("run", cfg, "--out", mnt, "--quiet").returncode == 0
    before = _snapshot(mnt)
    proc = subprocess_remount_ro(mnt)
    if proc.returncode != 0:
        pytest.skip(f"cannot remount read-only: {proc.stderr.strip()}")
    line = one_error_line(run_cli("run", cfg, "--out", mnt, "--quiet"))
    assert "cannot write there" in line and "Read-only file system" in line
    assert _snapshot(mnt) == before


def subprocess_remount_ro(target: Path) -> subprocess.CompletedProcess:
    return subprocess.run(["mount", "-o", "remount,ro", str(target)], capture_output=True, text=True)


def test_read_only_bind_mount(tmp_path, cfg, mnt):
    src = tmp_path / "src"
    src.mkdir()
    mount(mnt, "--bind", str(src))
    proc = subprocess.run(["mount", "-o", "remount,bind,ro", str(mnt)], capture_output=True, text=True)
    if proc.returncode != 0:
        pytest.skip(f"cannot make the bind mount read-only: {proc.stderr.strip()}")
    line = one_error_line(run_cli("run", cfg, "--out", mnt, "--quiet"))
    assert "Read-only file system" in line
    assert not any(src.iterdir())


def test_read_only_results_for_stats_compare_plot_and_doctor(tmp_path, mnt):
    """Each command that writes into a results folder says in one line that it cannot (they used
    to end in a PermissionError or OSError traceback), and nothing there changes."""
    from motorde.runner.runner import run_experiment

    mount(mnt, "-t", "tmpfs", "-o", "size=4m", "tmpfs")
    run_experiment(small_raw("ro", seeds=2, G_max=2), out=str(mnt))
    damaged = sorted((mnt / "ro" / "runs").glob("*.json"))[0]
    damaged.write_text("{")  # something for doctor --fix to move
    proc = subprocess_remount_ro(mnt)
    if proc.returncode != 0:
        pytest.skip(f"cannot remount read-only: {proc.stderr.strip()}")
    before = _snapshot(mnt)
    for args in (["stats", mnt, "--no-figures", "--n-boot", "100"],
                 ["compare", mnt, "--by", "variant", "--out", mnt / "cmp", "--no-figures"],
                 ["plot", mnt, "--experiment", "ro"]):
        res = runner.invoke(app, [*map(str, args)])
        assert res.exception is None or isinstance(res.exception, SystemExit), (args[0], repr(res.exception))
        errors = [ln for ln in res.output.splitlines() if ln.startswith("error:")]
        assert res.exit_code == 2 and len(errors) == 1 and "Read-only file system" in errors[0], (args[0], res.output)
    res = runner.invoke(app, ["doctor", str(mnt), "--fix"])
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert res.exit_code == 1 and "not fixed (Read-only file system)" in res.output, res.output
    assert _snapshot(mnt) == before


def test_folder_of_another_user(tmp_path, cfg):
    out = tmp_path / "not-mine"
    out.mkdir(mode=0o755)
    if os.geteuid() == 0:
        os.chown(out, 65534, 65534)  # user nobody's folder
        target = out / "results"
    else:  # tmp_path is ours: take a folder of root's
        target = Path("/") / "results"
    line = one_error_line(run_cli_without_root_powers("run", cfg, "--out", target, "--quiet"))
    assert "cannot write there" in line and "Permission denied" in line
    assert not any(out.iterdir())


def test_full_disk_then_identical_resume(tmp_path, mnt):
    from motorde.runner.runner import run_experiment

    ref = tmp_path / "ref"
    run_experiment(FULL_DISK_RAW, out=str(ref))
    cfg = write_config(tmp_path / "full.yaml", FULL_DISK_RAW)
    mount(mnt, "-t", "tmpfs", "-o", "size=120k", "tmpfs")
    line = one_error_line(run_cli("run", cfg, "--out", mnt, "--quiet"))
    assert "No space left on device" in line and "were stored and are kept" in line
    stored = sorted((mnt / "full" / "runs").glob("*.json"))
    assert 0 < len(stored) < 6
    kept = {p.name: p.read_bytes() for p in stored}
    proc = subprocess.run(["mount", "-o", "remount,size=20m", str(mnt)], capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    res = run_cli("run", cfg, "--out", mnt, "--quiet")
    assert res.returncode == 0, res.stderr
    assert f"{len(stored)} finished run(s) skipped" in res.stderr
    for name, data in kept.items():  # nothing lost, nothing rewritten
        assert (mnt / "full" / "runs" / name).read_bytes() == data
    got = result_columns(read_runs(mnt / "full" / "runs.csv"))
    want = result_columns(read_runs(ref / "full" / "runs.csv"))
    assert got.equals(want)
    assert not list((mnt / "full" / "runs").glob(".*.tmp")) and not list((mnt / "full" / "runs").glob("*.lock"))
    shutil.rmtree(ref)
