"""``motorde_cli.main``: the app's conventions (--version, -h, completion, value hints, ranges), and
`motorde run` / `motorde validate` on good and bad configs: one line naming the field, exit 2, no
traceback, nothing written into the results folder."""
from __future__ import annotations

import copy
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
import yaml
from typer.testing import CliRunner

from motorde import __version__
from motorde_cli.main import app
from tests.helpers import run_cli, run_cli_without_root_powers, small_raw, write_config

# every test writes its own config: no module-scoped fixture or state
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


# --- CLI conventions: --version, -h, completion, value hints, ranges ---
# CLI conventions: --version, -h on every command, shell completion, value hints instead of Python types.
COMMANDS = ["run", "validate", "options", "stats", "calibrate", "compare", "list", "show", "plot"]


def test_version():
    res = CliRunner().invoke(app, ["--version"])
    assert res.exit_code == 0 and res.stdout.strip() == f"motorde {__version__}"


def test_short_help_and_completion():
    res = CliRunner().invoke(app, ["-h"])
    assert res.exit_code == 0
    assert "--install-completion" in res.stdout and "--show-completion" in res.stdout
    for cmd in COMMANDS:
        assert re.search(rf"^\s+{cmd}\s", res.stdout, re.M), cmd


def test_every_command_shows_value_hints_not_types():
    for cmd in COMMANDS:
        res = CliRunner().invoke(app, [cmd, "-h"], terminal_width=100)
        assert res.exit_code == 0, (cmd, res.output)
        # typer's defaults were "<list[str]>", "<path>", "--force <bool>"
        assert not re.search(r"<(str|int|float|bool|path|list\[\w+\])>", res.stdout), (cmd, res.stdout)
    run = CliRunner().invoke(app, ["run", "-h"], terminal_width=100).stdout
    assert re.search(r"--out PATH", run) and re.search(r"--variant NAME", run) and re.search(r"--force\s{2,}", run)


def test_out_is_a_path_option_everywhere():
    import typer.main

    cli = typer.main.get_command(app)
    for name, cmd in cli.commands.items():
        for p in cmd.params:
            if "--out" in getattr(p, "opts", []):
                assert p.type_descriptor.is_path and p.metavar == "PATH", name


# every numeric flag, and a value out of its range (compare --n-boot 1e9 used to raise MemoryError)
OUT_OF_RANGE = {("run", "--seeds"): "0", ("run", "--jobs"): "5000", ("stats", "--n-boot"): "1000000000",
                ("compare", "--n-boot"): "1000000000", ("compare", "--alpha"): "1.5", ("plot", "--seed"): "-3",
                ("plot", "--t"): "nan", ("readings", "--jobs"): "0"}


def _numeric_options():
    import typer.main

    cli = typer.main.get_command(app)
    for name, cmd in cli.commands.items():
        for p in cmd.params:
            if p.param_type_name == "option" and p.bare_type() in ("int", "float"):  # its type's name
                yield name, p


def test_every_numeric_flag_states_its_range():
    found = set()
    for name, p in _numeric_options():
        flag = max(p.opts, key=len)
        found.add((name, flag))
        assert re.search(r"[\[(]-?[\d.]+, (-?[\d.]+|inf)[\])]|>= ?\d", p.help or ""), (name, flag, p.help)
    assert found == set(OUT_OF_RANGE), found ^ set(OUT_OF_RANGE)


def test_a_value_out_of_range_is_one_line_naming_the_flag(tmp_path):
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    targets = {"run": [str(root / "configs" / "exp1.yaml"), "--out", str(tmp_path / "r")],
               "stats": [str(root / "results"), "--out", str(tmp_path / "s")], "compare": [str(root / "results")],
               "plot": [str(root / "results"), "--run", "x"], "readings": [str(root / "configs" / "readings" / "study.yaml")]}
    for (cmd, flag), value in OUT_OF_RANGE.items():
        res = CliRunner().invoke(app, [cmd, *targets[cmd], flag, value])
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert res.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error:"), (cmd, flag, res.output)
        assert flag.lstrip("-") in lines[0] and "allowed" in lines[0], (cmd, flag, lines[0])
    assert not (tmp_path / "r").exists() and not (tmp_path / "s").exists()


def test_command_summaries_are_whole_at_any_width():
    """click cut each summary at ~45 characters with '...' even at 200 columns; the list now holds the
    first paragraph of every command's docstring, wrapped."""
    import inspect

    from typer.main import get_command

    group = get_command(app)
    for width in (80, 200):
        res = CliRunner().invoke(app, ["-h"], terminal_width=width)
        text = " ".join(res.stdout.split())
        assert "..." not in res.stdout.split("Commands:")[1]
        for name, cmd in group.commands.items():
            summary = " ".join(inspect.cleandoc(cmd.help or "").split("\n\n")[0].split())
            assert summary and summary in text, (width, name)


# --- the README's `motorde run` example ---
# Acceptance of the DC-motor core: the README's example command writes the documented rows.
ROOT = Path(__file__).resolve().parents[2]
REQUIRED = ["experiment", "algorithm", "variant", "seed", "mean_abs_error", "max_abs_error", "mean_nds", "u_min",
            "u_max", "diverged", "wall_seconds", "motorde_version", "git_commit", "config_hash"]


def test_exp1_two_seeds_one_variant(tmp_path):
    cmd = [sys.executable, "-m", "motorde_cli.main", "run", str(ROOT / "configs/exp1.yaml"), "--seeds", "2",
           "--variant", "current-to-rand/1", "--out", str(tmp_path), "--quiet"]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert res.returncode == 0, res.stderr
    df = pd.read_csv(tmp_path / "exp1" / "runs.csv")
    assert set(REQUIRED) <= set(df.columns)
    mde = df[df.algorithm == "mde"]
    assert len(mde) == 2 and set(mde.seed) == {0, 1} and set(mde.variant) == {"current-to-rand/1"}
    assert (df.algorithm == "oracle").sum() == 0  # a variant filter runs only what it names
    assert not df.diverged.any() and df.mean_abs_error.map(float).lt(5.0).all()
    npz = list((tmp_path / "exp1" / "runs").glob("mde__current-to-rand-1__s000__*.npz"))
    assert len(npz) == 1
    assert (tmp_path / "exp1" / "resolved_config.yaml").exists()


def test_readme_plot_examples_draw_runs_the_readme_makes_first():
    """git keeps runs.csv but not the per-run npz files, so on a fresh clone `plot` has nothing to draw
    in results/: every README `plot FOLDER` line must follow a `run ... --out FOLDER` line."""
    import re

    lines = [ln.split("#")[0] for ln in (ROOT / "README.md").read_text().splitlines() if "bin/motorde " in ln]
    made, plots = set(), 0
    for ln in lines:
        words = ln.split()
        cmd = words[words.index(next(w for w in words if w.endswith("bin/motorde"))) + 1]
        if cmd == "run" and "--out" in words:
            made.add(words[words.index("--out") + 1].rstrip("/"))
        elif cmd == "plot":
            plots += 1
            folder = words[words.index("plot") + 1].rstrip("/")
            assert folder in made, f"README: `{ln.strip()}` draws {folder}, which no earlier run line makes"
    assert plots >= 3
    assert re.search(r"motorde run configs/examples/drift_F_sweep\.yaml", (ROOT / "README.md").read_text())


# --- --set on the command line ---
# `motorde run/validate --set` on the command line: a bad key or value is one error line naming
# the field, exit 2, nothing written; a good one validates.
def _lines(result):
    return [ln for ln in result.output.splitlines() if ln.strip()]


def test_validate_accepts_a_good_set(tmp_path):
    p = write_config(tmp_path / "c.yaml", small_raw("v"))
    result = runner.invoke(app, ["validate", str(p), "--set", "optimiser.survival=j1", "--set", "optimiser.CR=0.6"])
    assert result.exit_code == 0, result.output
    assert "ok (dc_motor" in result.output


def test_bad_values_are_one_line_exit_2_nothing_written(tmp_path):
    p = write_config(tmp_path / "c.yaml", small_raw("v"))
    out = tmp_path / "results"
    for item, piece in (("optimiser.survival=best", "--set optimiser.survival: 'best' is not valid"),
                        ("optimiser.survivl=j1", "--set optimiser.survivl"),
                        ("optimiser.G_max=0", "--set optimiser.G_max: 0 is not valid")):
        for cmd in (["validate", str(p)], ["run", str(p), "--out", str(out), "--quiet"]):
            result = runner.invoke(app, [*cmd, "--set", item])
            lines = _lines(result)
            assert result.exit_code == 2, result.output
            assert len(lines) == 1 and lines[0].startswith("error:") and piece in lines[0], result.output
            assert "Traceback" not in result.output
    assert not out.exists()


# --- regression: values once accepted silently or reported at the wrong path ---
# Values once accepted silently or reported at the wrong path (issue 13, defect 5): L_p weights,
# a reversed load window, duplicate YAML keys, bounds of +-1e308, the path of a bad F; and YAML 1.1's
# string "5e-3", which is read as the number it is.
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


# --- regression: a resolved_config.yaml fed back as a config ---
# Every family's resolved_config.yaml can be fed back as a config and gives the same run keys
# (issue 13, defect 5; the benchmarks family used to refuse its own, so did the others).
CONFIGS = ["exp1.yaml", "exp4.yaml", "benchmarks.yaml", "cvt_mde.yaml", "cvt_goal_attainment.yaml",
           "ablations/noise_exp1.yaml"]


@pytest.mark.parametrize("name", CONFIGS)
def test_resolved_config_round_trip(tmp_path, name):
    from motorde.runner.config import load_yaml, resolve_points
    from motorde.runner.runner import expand
    from motorde.runner.runs_table import write_runs_csv

    _, points = resolve_points(load_yaml(ROOT / "configs" / name))
    for p in points:
        folder = tmp_path / p.name
        write_runs_csv(p.cfg, folder, p.labels)  # writes resolved_config.yaml as a batch does
        again = folder / "resolved_config.yaml"
        res = CliRunner().invoke(app, ["validate", str(again)])
        assert res.exit_code == 0, res.output
        _, back = resolve_points(load_yaml(again))
        assert len(back) == 1 and back[0].name == p.name
        assert [s.key for s in expand(back[0].cfg)] == [s.key for s in expand(p.cfg)]


def test_a_changed_derived_entry_is_refused(tmp_path):
    import yaml

    from motorde.runner.config import load_yaml, resolve_points
    from motorde.runner.runs_table import write_runs_csv

    _, points = resolve_points(load_yaml(ROOT / "configs" / "benchmarks.yaml"))
    write_runs_csv(points[0].cfg, tmp_path, None)
    raw = yaml.safe_load((tmp_path / "resolved_config.yaml").read_text())
    raw["algorithms"][0]["variants"] = raw["algorithms"][0]["variants"][:1]
    p = tmp_path / "edited.yaml"
    p.write_text(yaml.safe_dump(raw))
    res = CliRunner().invoke(app, ["validate", str(p)])
    assert res.exit_code == 2 and "algorithms[0].variants" in res.output and "derives itself" in res.output


# --- regression: size caps that validate passed and run crashed on ---
# Configs that `validate` once passed and `run` then crashed on (issue 13, defect 1) are refused by
# both, with one line naming the field, the cap and what is allowed; no results folder, no lock.
# (id, sections, substrings of the error line). Before: ValueError zero-size array (+ a stale
# .lock), OverflowError / MemoryError, ENAMETOOLONG, ValueError.
SIZE_CASES = [
    ("t_final-below-t_start", {"plant": {"t_final": 0.06}}, ["metrics.t_start", "0.1", "plant.t_final = 0.06"]),
    ("t_final-1e9", {"plant": {"t_final": 1e9}}, ["plant.t_final", "MAX_STEPS = 1000000"]),
    ("t_final-1e12", {"plant": {"t_final": 1e12}}, ["plant.t_final", "MAX_STEPS"]),
    ("dt-1e-300", {"plant": {"dt": 1e-300}}, ["plant.t_final", "MAX_STEPS", "plant.dt = 1e-300"]),
    ("t_start-100", {"metrics": {"t_start": 100}}, ["metrics.t_start", "100"]),
    ("window-memory", {"optimiser": {"NP": 10000}, "window": {"dw": 100.0}, "plant": {"t_final": 200.0}},
     ["optimiser.NP", "MAX_RUN_BYTES = 1024 MiB"]),
]


@pytest.mark.parametrize("name, sections, pieces", SIZE_CASES, ids=[c[0] for c in SIZE_CASES])
def test_refused_by_validate_and_run(tmp_path, name, sections, pieces):
    cfg = write_config(tmp_path / "c.yaml", small_raw("cap", **sections))
    out = tmp_path / "results"
    for args in (["validate", str(cfg)], ["run", str(cfg), "--out", str(out), "--quiet"]):
        res = runner.invoke(app, args)
        assert res.exit_code == 2 and res.exception is None or isinstance(res.exception, SystemExit), res.output
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert res.exit_code == 2 and len(lines) == 1 and lines[0].startswith("error:"), res.output
        for piece in pieces:
            assert piece in lines[0], (piece, lines[0])
    assert not out.exists()


@pytest.mark.parametrize("length", [151, 256, 300])
def test_long_experiment_name_is_refused(tmp_path, length):
    cfg = write_config(tmp_path / "c.yaml", small_raw("a" * length))
    res = runner.invoke(app, ["run", str(cfg), "--out", str(tmp_path / "r"), "--quiet"])
    assert res.exit_code == 2 and f"at most 150 characters (this one has {length})" in res.output
    assert not (tmp_path / "r").exists()


@pytest.mark.parametrize("name", ["caf\u00e9", "a/b", "a b", "-x"])
def test_name_characters_are_capped(tmp_path, name):
    cfg = write_config(tmp_path / "c.yaml", small_raw(name))
    res = runner.invoke(app, ["validate", str(cfg)])
    assert res.exit_code == 2 and "experiment" in res.output and "ASCII letters" in res.output


def test_every_shipped_config_is_within_the_caps():
    """The caps reject no shipped config (experiments, sweeps, ablations, calibration)."""
    configs = sorted(ROOT.glob("configs/**/*.yaml"))
    assert len(configs) >= 10
    res = runner.invoke(app, ["validate", *map(str, configs)])
    assert res.exit_code == 0, res.output
    assert res.output.count(": ok (") == len(configs)


# --- regression: unreadable config files ---
# A config that cannot be read (mode 000, a symlink loop) gets one line saying why, and the files
# after it on the `validate` command line are still checked (issue 13, defect 5).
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


# --- regression: validate never crashes or hangs ---
# `motorde validate` never crashes or hangs, and reports every file on its command line (issue 13,
# defect 2): overflowing numbers, a YAML nested 20,000 deep, an alias bomb, a FIFO, a 3 MB file.
def _bomb() -> str:
    """A valid config whose ``seeds`` is a list of 10 levels of 9 aliases each: ~3.5e9 leaves once
    expanded (its repr alone would take hours)."""
    levels = ["  - &l0 [x, x, x, x, x, x, x, x, x]"]
    levels += [f"  - &l{i} [" + ", ".join([f"*l{i - 1}"] * 9) + "]" for i in range(1, 10)]
    body = yaml.safe_dump(small_raw("bomb"), sort_keys=False)
    return body.replace("seeds: 2\n", "seeds:\n" + "\n".join(levels) + "\n")


HANG_CASES = {
    "dw-1e308.yaml": ("raw", small_raw("v", window={"dw": 1.0e308}), "window.dw"),
    "dt-big-int.yaml": ("raw", small_raw("v", plant={"dt": 100000000000}), "plant"),
    "dt-huge-int.yaml": ("text", "experiment: v\nalgorithms: [oracle]\nplant: {dt: " + "9" * 400 + "}\n",
                         "plant.dt: <integer of about 40"),
    "deep.yaml": ("text", "experiment: v\nalgorithms: [oracle]\ndescription: " + "[" * 20000 + "]" * 20000 + "\n",
                  "nested more than 64 levels deep"),
    "bomb.yaml": ("text", None, "once its aliases (*name) are expanded"),
    "big.yaml": ("text", "experiment: v\nalgorithms: [oracle]\ndescription: '" + "x" * 3_000_000 + "'\n",
                 "allowed: at most 262144 bytes"),
}


def test_every_file_reported_and_nothing_hangs(tmp_path):
    paths = []
    expected = []
    for name, (kind, content, piece) in HANG_CASES.items():
        p = tmp_path / name
        if kind == "raw":
            write_config(p, content)
        else:
            p.write_text(_bomb() if content is None else content)
        paths.append(p)
        expected.append(piece)
    fifo = tmp_path / "fifo.yaml"
    os.mkfifo(fifo)  # nobody ever writes to it: reading it would block forever
    paths.append(fifo)
    expected.append("is a FIFO (named pipe)")
    good = write_config(tmp_path / "good.yaml", small_raw("good"))
    proc = run_cli("validate", *paths, good, timeout=120)  # a hang fails here (TimeoutExpired)
    text = proc.stdout + proc.stderr
    assert proc.returncode == 2 and "Traceback" not in text, text
    errors = [ln for ln in proc.stderr.splitlines() if ln.strip()]  # one per bad file, in order
    assert len(errors) == len(paths), text
    for path, piece, line in zip(paths, expected, errors):
        assert line.startswith(f"error: {path}:") and piece in line, (piece, line)
    assert proc.stdout.split() == f"{good}: ok (dc_motor, 3 runs)".split()  # ok lines are the output"


def test_alias_bomb_is_refused_in_process():
    """The loader counts the expanded nodes without expanding (and _short never builds a full repr)."""
    import pytest

    from motorde.core.errors import UserError
    from motorde.runner.config import parse_config_text

    with pytest.raises(UserError, match=r"more than 200000 values"):
        parse_config_text(_bomb(), "bomb")


# --- validate's output: stdout, stderr, json ---
# `motorde validate`: ok lines on stdout (errors on stderr), and --format json for scripts.
def test_ok_on_stdout_error_on_stderr(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("experiment: x\nseeds: -3\n")
    res = CliRunner().invoke(app, ["validate", str(ROOT / "configs/exp1.yaml"), str(bad)])
    assert res.exit_code == 2
    assert "exp1.yaml: ok (dc_motor, 272 runs)" in res.stdout and "error" not in res.stdout
    assert "bad.yaml" in res.stderr and "seeds" in res.stderr and ": ok" not in res.stderr


def test_json(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("experiment: x\nseeds: -3\n")
    res = CliRunner().invoke(app, ["validate", str(ROOT / "configs/exp1.yaml"), str(bad), "--format", "json"])
    assert res.exit_code == 2
    recs = json.loads(res.stdout)
    assert recs[0] == {"config": str(ROOT / "configs/exp1.yaml"), "ok": True, "family": "dc_motor", "runs": 272,
                       "sweep_points": 0}
    assert recs[1]["ok"] is False and "seeds" in recs[1]["error"]


# --- validate on a reading overlay ---
# `motorde validate` on a reading overlay: it must compose with every shipped config of its
# family; an overlay whose reading block lacks its family is one error line, not a traceback.
def test_shipped_overlay_composes_with_its_family():
    res = runner.invoke(app, ["validate", str(ROOT / "configs" / "readings" / "survival-j1.yaml")])
    assert res.exit_code == 0, res.output
    assert "composes with 4 dc_motor config(s)" in res.output  # exp1-exp4


def test_overlay_without_family_is_one_line(tmp_path):
    folder = tmp_path / "readings"
    folder.mkdir()
    bad = folder / "nofam.yaml"
    bad.write_text("reading:\n  name: x\n  about: no family\noptimiser:\n  survival: j1\n")
    res = runner.invoke(app, ["validate", str(bad)])
    assert res.exit_code == 2 and isinstance(res.exception, SystemExit), res.output  # not a KeyError
    assert "Traceback" not in res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "reading" in lines[0] and "family" in lines[0], res.output


def test_overlay_without_about_is_one_line(tmp_path):
    # every overlay documents itself: the message names name, family and about, and all three are required
    bad = tmp_path / "noabout.yaml"
    bad.write_text("reading:\n  name: x\n  family: dc_motor\noptimiser:\n  survival: j1\n")
    res = runner.invoke(app, ["validate", str(bad)])
    assert res.exit_code == 2 and isinstance(res.exception, SystemExit), res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "about" in lines[0], res.output


def test_a_broken_config_beside_the_overlays_folder_does_not_fail_the_overlay(tmp_path):
    """The overlay is checked against the configs of its family in its folder's parent; a broken
    YAML file there is not the overlay's fault (it used to make a valid overlay fail)."""
    import shutil

    shutil.copy(ROOT / "configs" / "exp1.yaml", tmp_path / "exp1.yaml")
    (tmp_path / "broken.yaml").write_text("experiment: [unclosed\n")
    folder = tmp_path / "readings"
    folder.mkdir()
    shutil.copy(ROOT / "configs" / "readings" / "survival-j1.yaml", folder / "survival-j1.yaml")
    res = runner.invoke(app, ["validate", str(folder / "survival-j1.yaml")])
    assert res.exit_code == 0, res.output
    assert "composes with 1 dc_motor config(s)" in res.output


def test_an_overlay_of_an_unknown_family_does_not_validate(tmp_path):
    bad = tmp_path / "readings" / "nofam.yaml"
    bad.parent.mkdir()
    bad.write_text("reading:\n  name: x\n  family: dc_motr\n  about: a typo\noptimiser:\n  survival: j1\n")
    res = runner.invoke(app, ["validate", str(bad)])  # it used to say "ok (... composes with 0 configs)"
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and "reading.family: 'dc_motr'" in lines[0], res.output
