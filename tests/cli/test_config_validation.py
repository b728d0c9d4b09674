"""`motorde validate` / `motorde run` on bad configs: one line naming the field, exit 2, no
traceback, nothing written into the results folder."""
from __future__ import annotations

import copy

import pytest
from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import run_cli, small_raw, write_config

# every case writes its own config
pytestmark = pytest.mark.spread

runner = CliRunner()


def _set(raw: dict, dotted: str, value) -> dict:
    raw = copy.deepcopy(raw)
    node = raw
    *parents, last = dotted.split(".")
    for p in parents:
        node = node.setdefault(p, {}) if isinstance(node, dict) else node[int(p)]
    if isinstance(node, list):
        node[int(last)] = value
    else:
        node[last] = value
    return raw


BASE = small_raw("valid")
RAND2 = _set(BASE, "algorithms.0.variants", [{"name": "rand/2/dir", "F": 0.5}])

# (id, raw config or None, raw YAML text or None, substrings the error line must contain)
CASES = [
    ("unknown-top-key", _set(BASE, "seed", 3), None, ["seed", "did you mean 'seeds'"]),
    ("unknown-nested-key", _set(BASE, "optimiser.CRR", 0.5), None, ["optimiser.CRR", "did you mean 'CR'"]),
    ("unknown-section", _set(BASE, "optimizer", {"CR": 0.5}), None, ["optimizer", "did you mean 'optimiser'"]),
    ("type-int-as-string", _set(BASE, "optimiser.NP", "many"), None, ["optimiser.NP", "'many'", "an integer"]),
    ("type-float-as-list", _set(BASE, "plant.t_final", [1.0]), None, ["plant.t_final", "a number"]),
    ("type-bool-as-string", _set(BASE, "memory.enabled", "yes"), None, ["memory.enabled", "true/false"]),
    ("type-vector-length", _set(BASE, "plant.x0", [0.0, 0.0]), None, ["plant.x0", "exactly 3"]),
    ("type-section-as-list", _set(BASE, "plant", [1, 2]), None, ["plant", "a mapping"]),
    ("np-too-small-for-variant", _set(RAND2, "optimiser.NP", 4), None, ["optimiser.NP", "4"]),
    ("F-zero", _set(BASE, "algorithms.0.variants.0.F", 0.0), None, ["algorithms[0].variants[0].F", "a number in (0, 2]"]),
    ("F-negative", _set(BASE, "algorithms.0.variants.0.F", -0.5), None, ["algorithms[0].variants[0]", "(0, 2]"]),
    ("CR-above-1", _set(BASE, "optimiser.CR", 1.5), None, ["optimiser.CR", "1.5", "[0, 1]"]),
    ("CR-below-0", _set(BASE, "optimiser.CR", -0.1), None, ["optimiser.CR", "-0.1", "[0, 1]"]),
    ("bound-min-ge-max", _set(BASE, "bounds.p_min", [0.0, 1200.0, 0.0, 0.0, 0.0, -150.0]), None,
     ["bounds.p_min[1]", "1200", "below bounds.p_max[1]"]),
    ("u-min-ge-u-max", _set(BASE, "controller.u_min", 40.0), None, ["controller.u_min", "40"]),
    ("dw-not-multiple-of-dt", _set(BASE, "window.dw", 0.052), None, ["window.dw", "0.052", "whole multiple of plant.dt"]),
    ("tf-le-dw", _set(BASE, "plant.t_final", 0.05), None, ["plant.t_final", "0.05", "greater than window.dw"]),
    ("unknown-variant", _set(BASE, "algorithms.0.variants.0.name", "rand/9/bin"), None,
     ["algorithms[0].variants[0]", "rand/9/bin", "rand/1/bin", "current-to-rand/1"]),
    ("unknown-algorithm", _set(BASE, "algorithms.0", {"name": "gde3"}), None, ["algorithms[0].name", "gde3", "mde", "oracle"]),
    ("unknown-family", _set(BASE, "family", "dc_motr"), None, ["family", "dc_motr", "dc_motor"]),
    ("choice-not-allowed", _set(BASE, "optimiser.ranking", "j3"), None, ["optimiser.ranking", "'j3'", "lp, j1"]),
    ("seeds-zero", _set(BASE, "seeds", 0), None, ["seeds", "0"]),
    ("jobs-zero", _set(BASE, "jobs", 0), None, ["jobs", "0", "-1 for all cores"]),
    ("nan-value", _set(BASE, "plant.drift", float("nan")), None, ["plant.drift", "nan"]),
    ("dask-without-scheduler", _set(BASE, "backend", "dask"), None, ["scheduler", "None"]),
    ("experiment-dotdot", _set(BASE, "experiment", ".."), None, ["experiment", "'..'"]),
    ("missing-algorithms", {k: v for k, v in BASE.items() if k != "algorithms"}, None, ["algorithms", "required"]),
    ("sweep-unknown-key", _set(BASE, "sweep", {"optimiser.CRR": [0.5]}), None, ["sweep.optimiser.CRR", "did you mean 'optimiser.CR'"]),
    ("sweep-bad-value", _set(BASE, "sweep", {"optimiser.CR": [0.5, 2.0]}), None, ["sweep.optimiser.CR", "2.0", "[0, 1]"]),
    # user text in the message is printed as typed: a newline stays on the one line as "\n", and
    # rich markup in a key is neither parsed (a stray "[/]" used to raise) nor swallowed
    ("key-with-newline", _set(BASE, "plant.a\nb", 1), None, ["plant.a\\nb", "unknown key"]),
    ("key-markup-close-tag", _set(BASE, "plant.[/]", 1), None, ["plant.[/]", "unknown key"]),
    ("key-markup-style-tag", _set(BASE, "plant.[bold]dtt", 1), None, ["plant.[bold]dtt", "unknown key"]),
    ("not-yaml", None, "experiment: x\nalgorithms: [mde, {name: oracle\n", ["not valid YAML", "line"]),
    # PyYAML's reader refuses a control character while the loader is built (it used to escape as a traceback)
    ("control-character", None, "experiment: x\nseeds: \x07\n", ["not valid YAML", "#x0007", "line 2, column 8"]),
    ("yaml-not-mapping", None, "- experiment\n- x\n", ["<config>", "mapping"]),
    ("empty-file", None, "", ["<config>", "mapping"]),
]


def _write(tmp_path, raw, text):
    p = tmp_path / "bad.yaml"
    if raw is not None:
        write_config(p, raw)
    else:
        p.write_text(text)
    return p


def _one_error_line(result) -> str:
    lines = [ln for ln in result.output.splitlines() if ln.strip()]
    assert len(lines) == 1, result.output
    assert "Traceback" not in result.output
    assert lines[0].startswith("error:")
    return lines[0]


def test_base_config_is_valid(tmp_path):
    p = write_config(tmp_path / "ok.yaml", BASE)
    result = runner.invoke(app, ["validate", str(p)])
    assert result.exit_code == 0, result.output
    assert "ok (dc_motor, 3 runs)" in result.output


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_validate_rejects_with_one_line(tmp_path, case):
    _, raw, text, expected = case
    p = _write(tmp_path, raw, text)
    result = runner.invoke(app, ["validate", str(p)])
    assert result.exit_code == 2, result.output
    line = _one_error_line(result)
    for piece in expected:
        assert piece in line, (piece, line)


@pytest.mark.parametrize("case", CASES, ids=[c[0] for c in CASES])
def test_run_rejects_before_writing(tmp_path, case):
    _, raw, text, expected = case
    p = _write(tmp_path, raw, text)
    out = tmp_path / "results"
    result = runner.invoke(app, ["run", str(p), "--out", str(out), "--quiet"])
    assert result.exit_code == 2, result.output
    line = _one_error_line(result)
    assert expected[0] in line
    assert not out.exists()


def test_missing_file(tmp_path):
    result = runner.invoke(app, ["validate", str(tmp_path / "nope.yaml")])
    assert result.exit_code == 2
    assert "file not found" in _one_error_line(result)


def test_directory_instead_of_file(tmp_path):
    result = runner.invoke(app, ["validate", str(tmp_path)])
    assert result.exit_code == 2
    assert "is a directory" in _one_error_line(result)


def test_binary_file(tmp_path):
    p = tmp_path / "x.yaml"
    p.write_bytes(b"\xff\xfe\x00\x81garbage")
    result = runner.invoke(app, ["validate", str(p)])
    assert result.exit_code == 2
    _one_error_line(result)


def test_validate_reports_every_bad_file_and_passes_good_ones(tmp_path):
    good = write_config(tmp_path / "good.yaml", BASE)
    bad = write_config(tmp_path / "bad.yaml", _set(BASE, "optimiser.CR", 3.0))
    result = runner.invoke(app, ["validate", str(bad), str(good), str(tmp_path / "missing.yaml")])
    assert result.exit_code == 2
    lines = [ln for ln in result.output.splitlines() if ln.strip()]
    assert len(lines) == 3 and lines[0].startswith("error:") and "ok" in lines[1] and lines[2].startswith("error:")


def test_unknown_variant_on_command_line_is_rejected_before_writing(tmp_path):
    p = write_config(tmp_path / "c.yaml", BASE)
    out = tmp_path / "results"
    result = runner.invoke(app, ["run", str(p), "--out", str(out), "--variant", "best/9/bin", "--quiet"])
    assert result.exit_code == 2
    assert "--variant" in _one_error_line(result)
    assert not out.exists()


def test_np_variant_check_names_the_variant():
    """The family's cross-check (reached when the schema floor allows a smaller NP)."""
    from motorde.core.errors import ConfigError
    from motorde.families.dc_motor import family as dc_motor_family
    from motorde.runner.config import resolve_config

    cfg = resolve_config(RAND2)
    cfg["optimiser"]["NP"] = 4
    with pytest.raises(ConfigError, match=r"optimiser.NP: 4 .* at least 5 for variant rand/2/dir"):
        dc_motor_family.check(cfg)


@pytest.mark.parametrize("case", [CASES[1], CASES[9], CASES[29]], ids=["unknown-key", "F-zero", "not-yaml"])
def test_real_subprocess_exit_code_and_no_traceback(tmp_path, case):
    _, raw, text, expected = case
    p = _write(tmp_path, raw, text)
    out = tmp_path / "results"
    for args in (["validate", p], ["run", p, "--out", out, "--quiet"]):
        proc = run_cli(*args)
        assert proc.returncode == 2
        assert "Traceback" not in proc.stderr + proc.stdout
        lines = [ln for ln in (proc.stderr + proc.stdout).splitlines() if ln.strip()]
        assert len(lines) == 1 and expected[0] in lines[0]
    assert not out.exists()
