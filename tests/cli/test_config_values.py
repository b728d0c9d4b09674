"""Values once accepted silently or reported at the wrong path (issue 13, defect 5): L_p weights,
a reversed load window, duplicate YAML keys, bounds of +-1e308, the path of a bad F; and YAML 1.1's
string "5e-3", which is read as the number it is."""
from __future__ import annotations

import pytest
import yaml
from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import small_raw

runner = CliRunner()
BASE_TEXT = yaml.safe_dump(small_raw("vals"), sort_keys=False)


def _line(tmp_path, text: str) -> str:
    p = tmp_path / "c.yaml"
    p.write_text(text)
    res = runner.invoke(app, ["validate", str(p)])
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error:"), res.output
    return lines[0]


@pytest.mark.parametrize("family_raw", ["dc_motor", "benchmarks"])
@pytest.mark.parametrize("weights", [[0, 0], [-1, -1], [1, -0.5]])
def test_lp_weights(tmp_path, family_raw, weights):
    raw = small_raw("vals", decision={"weights": weights})
    if family_raw == "benchmarks":
        raw = {"experiment": "vals", "family": "benchmarks", "algorithms": ["nsga2"], "decision": {"weights": weights}}
    line = _line(tmp_path, yaml.safe_dump(raw))
    assert "decision.weights" in line and (">= 0" in line or "[0, inf)" in line), line


def test_reversed_load_window(tmp_path):
    line = _line(tmp_path, yaml.safe_dump(small_raw("vals", plant={"load_window": [2.0, 1.0]})))
    assert "plant.load_window: [2.0, 1.0]" in line and "t_on < t_off" in line


@pytest.mark.parametrize("dup", ["top", "nested"])
def test_duplicate_keys(tmp_path, dup):
    text = BASE_TEXT + ("seeds: 3\n" if dup == "top" else "plant:\n  dt: 0.01\n")
    line = _line(tmp_path, text)
    assert "given twice" in line and "line" in line


def test_bounds_of_1e308(tmp_path):
    raw = small_raw("vals", bounds={"p_min": [-1e308] * 6, "p_max": [1e308] * 6})
    line = _line(tmp_path, yaml.safe_dump(raw))
    assert "bounds.p_min[0]: -1e+308" in line and "[-1e+200, 1e+200]" in line


def test_bad_F_names_the_F_key(tmp_path):
    raw = small_raw("vals")
    raw["algorithms"][0]["variants"][0]["F"] = 3.0
    line = _line(tmp_path, yaml.safe_dump(raw))
    assert "algorithms[0].variants[0].F: 3.0 is not valid; allowed: a number in (0, 2]" in line


@pytest.mark.parametrize("text, value", [("5e-3", 0.005), ("50e-4", 0.005), ("1E-2", 0.01), ("+1e-2", 0.01)])
def test_exponent_without_dot_is_a_number(tmp_path, text, value):
    from motorde.runner.config import load_yaml, resolve_config
    from motorde.runner.runner import expand

    p = tmp_path / "c.yaml"
    p.write_text(BASE_TEXT.replace("  t_final: 0.15\n", f"  t_final: 0.15\n  dt: {text}\n"))
    raw = load_yaml(p)
    assert raw["plant"]["dt"] == value and isinstance(raw["plant"]["dt"], float)
    res = runner.invoke(app, ["validate", str(p)])
    assert res.exit_code == 0, res.output
    explicit = small_raw("vals", plant={"dt": value})
    assert [s.key for s in expand(resolve_config(raw))] == [s.key for s in expand(resolve_config(explicit))]
