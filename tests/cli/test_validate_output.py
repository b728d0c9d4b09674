"""`motorde validate`: ok lines on stdout (errors on stderr), and --format json for scripts."""
import json
from pathlib import Path

from typer.testing import CliRunner

from motorde_cli.main import app

ROOT = Path(__file__).resolve().parents[2]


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
