"""`motorde calibrate CONFIG --out DIR` never writes over the config it reads."""
import shutil
from pathlib import Path

from typer.testing import CliRunner

from motorde_cli.main import app

ROOT = Path(__file__).resolve().parents[2]


def test_the_output_never_replaces_the_config_it_reads(tmp_path):
    config = tmp_path / "calibration.yaml"  # the name of the file calibrate writes
    shutil.copy(ROOT / "configs" / "cvt_calibration.yaml", config)
    before = config.read_bytes()
    res = CliRunner().invoke(app, ["calibrate", str(config), "--out", str(tmp_path)])
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1 and "calibration.yaml there is the config" in lines[0], res.output
    assert config.read_bytes() == before and not (tmp_path / "calibration.csv").exists()
