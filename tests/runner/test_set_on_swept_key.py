"""`--set` of a key the config sweeps is refused (the sweep would overwrite it at every point,
so the run would silently not be what the command line says); other keys still compose."""
from __future__ import annotations

import pytest
from typer.testing import CliRunner

from motorde.core.errors import ConfigError
from motorde.runner.runner import prepare_points
from motorde_cli.main import app
from tests.helpers import small_raw, write_config

RAW = small_raw("sw", seeds=1, G_max=5, oracle=False, sweep={"optimiser.CR": [0.5, 0.8], "u_max": [30, 48]})


@pytest.mark.parametrize("item, named", [("optimiser.CR=0.9", "sweep.optimiser.CR"),
                                         ("controller.u_max=40", "sweep.u_max")])   # a leaf-name sweep key too
def test_set_of_a_swept_key_is_an_error_naming_the_sweep(item, named):
    with pytest.raises(ConfigError) as err:
        prepare_points(RAW, sets=[item])
    assert err.value.path == f"--set {item.split('=')[0]}" and named in err.value.allowed


def test_set_of_another_key_composes_with_the_sweep():
    _, points = prepare_points(RAW, sets=["optimiser.NP=20"])
    assert len(points) == 4 and all(p.cfg["optimiser"]["NP"] == 20 for p in points)


def test_cli_gives_one_line_and_exit_2(tmp_path):
    cfg = write_config(tmp_path / "sw.yaml", RAW)
    res = CliRunner().invoke(app, ["run", str(cfg), "--dry-run", "--set", "optimiser.CR=0.9"])
    assert res.exit_code == 2, res.output
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert len(lines) == 1 and "--set optimiser.CR" in lines[0] and "Traceback" not in res.output
