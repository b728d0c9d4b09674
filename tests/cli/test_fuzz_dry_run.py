"""Fuzzing `motorde run --dry-run` (resolve, plan, print the runs, write nothing) with a fixed
example budget, plus the replay of every kept regression case (tests/cli/fuzz_regressions/: each
input that once crashed or hung validate or run, shrunk to a small file).

To keep a new crash: Hypothesis prints the shrunk input as the falsifying example; save it as a
YAML file in fuzz_regressions/ with a first comment line saying what it did ("# expect: ok" on
the second line when it is a valid config)."""
from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import dump_yaml, mutated_configs, mutated_yaml

pytestmark = pytest.mark.spread

runner = CliRunner()
REGRESSIONS = sorted((Path(__file__).parent / "fuzz_regressions").glob("*.yaml"))
BUDGET = settings(max_examples=100, deadline=None, suppress_health_check=list(HealthCheck), database=None)


def _dry_run(tmp: Path, text: str):
    p = tmp / "c.yaml"
    p.write_text(text)
    out = tmp / "results"
    res = runner.invoke(app, ["run", str(p), "--dry-run", "--out", str(out)])
    assert res.exception is None or isinstance(res.exception, SystemExit), (text, repr(res.exception), res.output)
    assert "Traceback" not in res.output and "internal error" not in res.output, res.output
    assert res.exit_code in (0, 2), (text, res.output)
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    if res.exit_code == 2:
        assert len(lines) == 1 and lines[0].startswith("error:"), res.output
    else:
        assert lines[-1].startswith("dry run: ") and lines[-1].endswith("nothing written"), res.output
        assert all(ln.startswith("todo ") for ln in lines[:-1]), res.output
    assert not out.exists()  # a dry run writes nothing, valid or not
    return res


@BUDGET
@given(raw=mutated_configs())
def test_generated_configs_never_crash_dry_run(tmp_path_factory, raw):
    _dry_run(tmp_path_factory.mktemp("d", numbered=True), dump_yaml(raw))


@BUDGET
@given(text=mutated_yaml())
def test_mutated_yaml_never_crashes_dry_run(tmp_path_factory, text):
    _dry_run(tmp_path_factory.mktemp("m", numbered=True), text)


def test_regression_cases_are_kept():
    assert len(REGRESSIONS) >= 15


@pytest.mark.parametrize("case", REGRESSIONS, ids=[p.stem for p in REGRESSIONS])
def test_regression_case(tmp_path, case):
    text = case.read_text()
    want = 0 if "# expect: ok" in text.splitlines()[1] else 2
    res = runner.invoke(app, ["validate", str(case)])
    assert res.exception is None or isinstance(res.exception, SystemExit), repr(res.exception)
    assert res.exit_code == want and "Traceback" not in res.output, res.output
    assert _dry_run(tmp_path, text).exit_code == want
