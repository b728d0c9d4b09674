"""`motorde readings` on bad input: one line naming the field, exit 2, no traceback, nothing written."""
from __future__ import annotations

import yaml

from pathlib import Path

from tests.helpers import run_cli, tiny_study

ROOT = Path(__file__).resolve().parents[2]


def test_bad_study_is_one_line_and_exit_2(tmp_path):
    path = tiny_study(tmp_path)
    raw = yaml.safe_load(path.read_text())
    raw["factors"][0]["levels"] = ["pareto", "j1", "x"]
    path.write_text(yaml.safe_dump(raw))
    proc = run_cli("readings", path, "--quiet")
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip()]
    assert proc.returncode == 2 and len(lines) == 1 and "factors[0].levels" in lines[0], proc.stderr
    assert "Traceback" not in proc.stderr and not (tmp_path / "readings").exists()


def test_bad_until_is_rejected(tmp_path):
    proc = run_cli("readings", tiny_study(tmp_path), "--until", "later", "--quiet")
    assert proc.returncode == 2 and "--until" in proc.stderr and "Traceback" not in proc.stderr


def test_validate_accepts_the_study_and_names_a_bad_one(tmp_path):
    proc = run_cli("validate", "configs/readings/study.yaml", cwd=ROOT)
    assert proc.returncode == 0 and "reading study" in proc.stdout + proc.stderr, proc.stderr
    path = tiny_study(tmp_path)
    raw = yaml.safe_load(path.read_text())
    raw["followup"]["factors"] = 9
    path.write_text(yaml.safe_dump(raw))
    proc = run_cli("validate", path)
    assert proc.returncode == 2 and "followup.factors" in proc.stderr and "Traceback" not in proc.stderr


def test_a_plugin_optimiser_in_a_study_experiment_needs_the_plugin(tmp_path):
    """`--plugin` reaches the study's experiments: their algorithms may be a plugin's."""
    from typer.testing import CliRunner

    from motorde.core import plugins
    from motorde_cli.main import app

    study = tiny_study(tmp_path)
    raw = yaml.safe_load((tmp_path / "exp1.yaml").read_text())
    raw["algorithms"].append({"name": "gauss_search", "params": {"sigma": 0.1}})
    (tmp_path / "exp1.yaml").write_text(yaml.safe_dump(raw, sort_keys=False))
    without = CliRunner().invoke(app, ["readings", str(study), "--plan"])
    assert without.exit_code == 2 and len(without.output.strip().splitlines()) == 1
    assert "exp1: algorithms[3].name: 'gauss_search' is not valid" in without.output
    plugin = Path(__file__).resolve().parents[2] / "examples" / "my_optimiser.py"
    try:
        plan = CliRunner().invoke(app, ["readings", str(study), "--plan", "--plugin", str(plugin)])
    finally:
        plugins.forget("my_optimiser")
        plugins.reset_requested()
    assert plan.exit_code == 0, plan.output
    # exp1's screening: 24 runs of its own algorithms (as in every tiny study), and gauss_search's
    # 2 seeds in each of the 4 design rows
    assert "screening: 72 runs (exp1 32, exp2 16, exp3 16, exp4 8)" in plan.output
