"""Fuzzing `motorde validate`: generated configs and mutated YAML never give a traceback, and
the exit code is always 0 (valid) or 2 (one error line). Some failing cases also go through
`motorde run`, which must print the same error and write nothing."""
from __future__ import annotations

from pathlib import Path

from hypothesis import HealthCheck, assume, given, settings
from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import dump_yaml, mutated_configs, mutated_yaml

runner = CliRunner()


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


FUZZ = settings(max_examples=500, deadline=None, suppress_health_check=list(HealthCheck), database=None)


def test_generated_configs_never_crash_validate(tmp_path_factory):
    counts = [0, 0]  # [valid, rejected] of this test's own examples

    @FUZZ
    @given(raw=mutated_configs())
    def one(raw):
        result, _ = _validate(tmp_path_factory.mktemp("c", numbered=True), dump_yaml(raw))
        counts[result.exit_code == 2] += 1

    one()
    # the fuzzer must reach both sides of the check, or it tests only one of them
    assert counts[1] > 50 and counts[0] > 5, counts


def test_mutated_yaml_never_crashes_validate(tmp_path_factory):
    rejected = [0]

    @FUZZ
    @given(text=mutated_yaml())
    def one(text):
        result, _ = _validate(tmp_path_factory.mktemp("y", numbered=True), text)
        rejected[0] += result.exit_code == 2

    one()
    assert rejected[0] > 50, rejected


@settings(max_examples=6, deadline=None, suppress_health_check=list(HealthCheck), database=None)
@given(raw=mutated_configs())
def test_failing_cases_fail_the_same_way_in_run(tmp_path_factory, raw):
    tmp = tmp_path_factory.mktemp("r", numbered=True)
    result, path = _validate(tmp, dump_yaml(raw))
    assume(result.exit_code == 2)
    out = tmp / "results"
    ran = runner.invoke(app, ["run", str(path), "--out", str(out), "--quiet"])
    assert ran.exit_code == 2 and "Traceback" not in ran.output
    assert ran.output.strip() == result.output.strip().replace(f"{path}: ", "", 1)
    assert not out.exists()
