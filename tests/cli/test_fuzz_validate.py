"""Fuzzing `motorde validate`: generated configs and mutated YAML never give a traceback, and
the exit code is always 0 (valid) or 2 (one error line). Some failing cases also go through
`motorde run`, which must print the same error and write nothing."""
from __future__ import annotations

import copy
from pathlib import Path

import yaml
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from typer.testing import CliRunner

from motorde_cli.main import app
from reliability_helpers import small_raw

runner = CliRunner()
COUNTS = {"configs": [0, 0], "yaml": [0, 0]}  # [valid, rejected]
BASE = small_raw("fuzz")
BASE["sweep"] = {}
BASE_TEXT = Path(__file__).resolve().parents[2].joinpath("configs", "exp1.yaml").read_text()

PATHS = [("seeds",), ("base_seed",), ("jobs",), ("backend",), ("scheduler",), ("family",), ("experiment",),
         ("plant",), ("plant", "dt"), ("plant", "t_final"), ("plant", "x0"), ("plant", "noise_std"),
         ("plant", "load_window"), ("plant", "clip_u"), ("window", "dw"), ("window", "quadrature"),
         ("controller", "u_min"), ("controller", "u_max"), ("controller", "timing"), ("bounds", "p_min"),
         ("bounds", "p_max"), ("optimiser", "NP"), ("optimiser", "CR"), ("optimiser", "G_max"),
         ("optimiser", "ranking"), ("decision", "weights"), ("filter", "alpha"), ("memory",),
         ("metrics", "diverge_abs_error"), ("algorithms",), ("algorithms", 0), ("algorithms", 0, "name"),
         ("algorithms", 0, "variants"), ("algorithms", 0, "variants", 0), ("algorithms", 0, "variants", 0, "F"),
         ("algorithms", 0, "variants", 0, "K"), ("algorithms", 0, "variants", 0, "name"), ("algorithms", 1),
         ("sweep",), ("sweep", "optimiser.CR"), ("sweep", "u_max"), ("sweep", "F"), ("sweep", "window.dw"),
         ("sweep", "nonsense.key"), ("optimiser", "CRR"), ("bogus",)]

scalars = st.one_of(
    st.none(), st.booleans(), st.integers(-10**6, 10**6), st.integers(), st.floats(allow_nan=True),
    st.floats(-3, 3), st.sampled_from([0, 1, -1, 0.0, 0.005, 0.05, 1e-300, 1e300, 2, 5, 25, 0.5, 1.0]),
    st.text(max_size=12), st.sampled_from(["mde", "oracle", "rand/1/bin", "rand/2/dir", "lp", "dask", "..", "",
                                           "current-to-rand/1", "nsga2", "dc_motor"]))
# keys: arbitrary short text, plus a few that once broke the one-line error (a newline, rich markup)
keys = st.one_of(st.text(max_size=6), st.sampled_from(["\n", "a\nb", "[/]", "[bold]x", "\x1b[31m", "\t"]))
values = st.recursive(scalars, lambda inner: st.one_of(st.lists(inner, max_size=7),
                                                       st.dictionaries(keys, inner, max_size=3)),
                      max_leaves=12)


def _put(raw, path, value, delete):
    node = raw
    for step in path[:-1]:
        try:
            node = node[step]
        except (KeyError, IndexError, TypeError):
            return
    last = path[-1]
    try:
        if delete:
            del node[last]
        else:
            node[last] = value
    except (KeyError, IndexError, TypeError):
        pass


@st.composite
def mutated_configs(draw):
    raw = copy.deepcopy(BASE)
    for _ in range(draw(st.integers(1, 4))):
        _put(raw, draw(st.sampled_from(PATHS)), draw(values), draw(st.booleans()) and draw(st.booleans()))
    return raw


def _validate(tmp: Path, text: str):
    p = tmp / "fuzz.yaml"
    p.write_text(text)
    result = runner.invoke(app, ["validate", str(p)])
    assert result.exception is None or isinstance(result.exception, SystemExit), (
        text, repr(result.exception), result.output)
    assert "Traceback" not in result.output and "internal error" not in result.output, result.output
    assert result.exit_code in (0, 2), (text, result.output)
    if result.exit_code == 2:
        lines = [ln for ln in result.output.splitlines() if ln.strip()]
        assert len(lines) == 1 and lines[0].startswith("error:"), result.output
    return result, p


def _dump(raw) -> str:
    try:
        return yaml.safe_dump(raw, sort_keys=False)
    except (yaml.YAMLError, ValueError):  # e.g. a key yaml cannot represent
        return yaml.safe_dump(str(raw))


FUZZ = settings(max_examples=500, deadline=None, suppress_health_check=list(HealthCheck), database=None)


@FUZZ
@given(raw=mutated_configs())
def test_generated_configs_never_crash_validate(tmp_path_factory, raw):
    result, _ = _validate(tmp_path_factory.mktemp("c", numbered=True), _dump(raw))
    COUNTS["configs"][result.exit_code == 2] += 1


@st.composite
def mutated_yaml(draw):
    lines = BASE_TEXT.splitlines(keepends=True)
    for _ in range(draw(st.integers(1, 5))):
        op = draw(st.sampled_from(["insert", "delete", "replace", "dup_line", "drop_line", "swap_lines", "indent"]))
        text = "".join(lines)
        i = draw(st.integers(0, max(len(text) - 1, 0)))
        junk = draw(st.text(alphabet=":-[]{}'\"\n #&*!%|>,?@`\t\\0123456789.eE+\x00\x07\x1b\x85", min_size=1, max_size=6))
        if op == "insert":
            text = text[:i] + junk + text[i:]
        elif op == "delete":
            text = text[:i] + text[i + draw(st.integers(1, 20)):]
        elif op == "replace":
            text = text[:i] + junk + text[i + len(junk):]
        lines = text.splitlines(keepends=True) or [""]
        j = draw(st.integers(0, len(lines) - 1))
        if op == "dup_line":
            lines.insert(j, lines[j])
        elif op == "drop_line":
            del lines[j]
            lines = lines or [""]
        elif op == "swap_lines":
            k = draw(st.integers(0, len(lines) - 1))
            lines[j], lines[k] = lines[k], lines[j]
        elif op == "indent":
            lines[j] = "  " + lines[j]
    return "".join(lines)


@FUZZ
@given(text=mutated_yaml())
def test_mutated_yaml_never_crashes_validate(tmp_path_factory, text):
    result, _ = _validate(tmp_path_factory.mktemp("y", numbered=True), text)
    COUNTS["yaml"][result.exit_code == 2] += 1


@settings(max_examples=6, deadline=None, suppress_health_check=list(HealthCheck), database=None)
@given(raw=mutated_configs())
def test_failing_cases_fail_the_same_way_in_run(tmp_path_factory, raw):
    tmp = tmp_path_factory.mktemp("r", numbered=True)
    result, path = _validate(tmp, _dump(raw))
    assume(result.exit_code == 2)
    out = tmp / "results"
    ran = runner.invoke(app, ["run", str(path), "--out", str(out), "--quiet"])
    assert ran.exit_code == 2 and "Traceback" not in ran.output
    assert ran.output.strip() == result.output.strip().replace(f"{path}: ", "", 1)
    assert not out.exists()


def test_fuzzer_tried_both_kinds():
    """Guards against a fuzzer that only ever produced valid (or only invalid) input."""
    total = sum(sum(v) for v in COUNTS.values())
    if total == 0:
        import pytest
        pytest.skip("run together with the fuzz tests")
    print(f"\nfuzz counts [valid, rejected]: {COUNTS}")
    assert COUNTS["configs"][1] > 50 and COUNTS["yaml"][1] > 50
    assert COUNTS["configs"][0] + COUNTS["yaml"][0] > 5
