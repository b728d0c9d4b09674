"""`motorde run/validate --set` on the command line: a bad key or value is one error line naming
the field, exit 2, nothing written; a good one validates."""
from __future__ import annotations

from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import small_raw, write_config

runner = CliRunner()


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
