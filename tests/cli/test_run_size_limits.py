"""Configs that `validate` once passed and `run` then crashed on (issue 13, defect 1) are refused by
both, with one line naming the field, the cap and what is allowed; no results folder, no lock."""
from __future__ import annotations

from pathlib import Path

import pytest
from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import small_raw, write_config

runner = CliRunner()
ROOT = Path(__file__).resolve().parents[2]

# (id, sections, substrings of the error line). Before: ValueError zero-size array (+ a stale
# .lock), OverflowError / MemoryError, ENAMETOOLONG, ValueError.
CASES = [
    ("t_final-below-t_start", {"plant": {"t_final": 0.06}}, ["metrics.t_start", "0.1", "plant.t_final = 0.06"]),
    ("t_final-1e9", {"plant": {"t_final": 1e9}}, ["plant.t_final", "MAX_STEPS = 1000000"]),
    ("t_final-1e12", {"plant": {"t_final": 1e12}}, ["plant.t_final", "MAX_STEPS"]),
    ("dt-1e-300", {"plant": {"dt": 1e-300}}, ["plant.t_final", "MAX_STEPS", "plant.dt = 1e-300"]),
    ("t_start-100", {"metrics": {"t_start": 100}}, ["metrics.t_start", "100"]),
    ("window-memory", {"optimiser": {"NP": 10000}, "window": {"dw": 100.0}, "plant": {"t_final": 200.0}},
     ["optimiser.NP", "MAX_RUN_BYTES = 1024 MiB"]),
]


@pytest.mark.parametrize("name, sections, pieces", CASES, ids=[c[0] for c in CASES])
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
