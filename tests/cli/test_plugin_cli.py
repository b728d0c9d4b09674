"""`motorde --plugin MODULE` anywhere on the line, for every command; a broken plugin is one line."""
from __future__ import annotations

from pathlib import Path

from tests.helpers import run_cli, small_raw, write_config

ROOT = Path(__file__).resolve().parents[2]
EXAMPLE = ROOT / "examples" / "my_optimiser.py"


def test_plugin_names_reach_validate_list_and_options(tmp_path):
    raw = small_raw("plc", oracle=False)
    raw["algorithms"] = [{"name": "gauss_search", "params": {"sigma": 0.1}}]
    cfg = write_config(tmp_path / "plc.yaml", raw)
    without = run_cli("validate", cfg)
    assert without.returncode == 2 and "gauss_search" in without.stderr
    ok = run_cli("validate", cfg, "--plugin", EXAMPLE)  # after the command's arguments
    assert ok.returncode == 0, ok.stderr
    listed = run_cli("--plugin", EXAMPLE, "list", "algorithms", "dc_motor")  # before the command
    assert listed.returncode == 0 and "gauss_search" in listed.stdout
    shown = run_cli("options", f"--plugin={EXAMPLE}", "--format", "json")
    assert shown.returncode == 0 and "sigma" in shown.stdout


def test_a_broken_plugin_is_one_line_and_exit_2(tmp_path):
    bad = tmp_path / "pl_broken.py"
    bad.write_text("import motorde\nraise RuntimeError('half-written plugin')\n")
    cfg = write_config(tmp_path / "ok.yaml", small_raw("ok"))
    proc = run_cli("validate", cfg, "--plugin", bad)
    assert proc.returncode == 2
    assert "Traceback" not in proc.stderr and len(proc.stderr.strip().splitlines()) == 1
    assert "plugin pl_broken: import failed at pl_broken.py:2 (RuntimeError: half-written plugin)" in proc.stderr
