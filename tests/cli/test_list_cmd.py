"""`motorde list configs|algorithms|variants|runs`."""
from pathlib import Path

import pandas as pd
from typer.testing import CliRunner

from motorde_cli.main import app
from tests.helpers import cli_json

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "results"


def test_list():
    configs = {Path(r["config"]).name: r for r in cli_json("list", "configs", str(ROOT / "configs"))}
    assert configs["exp1.yaml"]["experiment"] == "exp1" and configs["cvt_mde.yaml"]["family"] == "cvt"
    algs = {(r["family"], r["algorithm"]) for r in cli_json("list", "algorithms")}
    assert {("dc_motor", "oracle"), ("dc_motor", "pso"), ("cvt", "goal_attainment")} <= algs
    de = {r["variant"]: r["uses K"] for r in cli_json("list", "variants")}
    assert de["current-to-rand/1"] is True and de["rand/1/bin"] is False and len(de) == 9
    exp1 = {r["variant"]: r for r in cli_json("list", "variants", str(ROOT / "configs/exp1.yaml"))}
    assert exp1["current-to-rand/1"]["K"] == 0.4 and exp1["oracle"]["runs"] == 1 and exp1["rand/1/bin"]["runs"] == 30
    runs = cli_json("list", "runs", str(RESULTS))
    assert len([r for r in runs if r["experiment"] == "exp1"]) == len(pd.read_csv(RESULTS / "exp1" / "runs.csv"))
    assert CliRunner().invoke(app, ["list", "widgets"]).exit_code == 2


def test_list_configs_reads_each_files_family():
    configs = {Path(r["config"]).as_posix().split("configs/")[-1]: r for r in cli_json("list", "configs", str(ROOT / "configs"))}
    assert configs["readings/cvt-matlab-2007.yaml"]["family"] == "reading overlay (cvt)"   # was labelled dc_motor
    assert configs["readings/survival-j1.yaml"]["family"] == "reading overlay (dc_motor)"
    assert configs["readings/survival-j1.yaml"]["description"]                           # its `about:` line
    assert configs["readings/study.yaml"]["family"] == "reading study"
    assert configs["cvt_calibration.yaml"]["family"] == "cvt calibration"


def test_list_families_plants_and_controllers_say_who_registered_them():
    from motorde.problems import online_window as ow
    from tests.helpers import law, law_jit, oscillator

    fams = {r["family"]: r for r in cli_json("list", "families")}
    assert {"dc_motor", "cvt", "benchmarks", "online"} <= set(fams)
    assert fams["online"]["registered by"] == "motorde" and fams["online"]["module"] == "motorde.families.online.family"
    ow.register_plant("ls_osc", oscillator(state_names=("pos", "vel")))
    ow.register_controller("ls_law", law, gains={"k": 3.0}, jit=law_jit)
    try:
        plants = {r["plant"]: r for r in cli_json("list", "plants")}
        assert plants["ls_osc"] == {"plant": "ls_osc", "states": "pos, vel", "parameters": "3", "fast path": True,
                                    "registered by": "__main__"}
        ctls = {r["controller"]: r for r in cli_json("list", "controllers")}
        assert ctls["ls_law"]["gains"] == "k=3" and ctls["ls_law"]["fast path"] is True
    finally:
        del ow.PLANTS["ls_osc"], ow.CONTROLLERS["ls_law"]
    bad = CliRunner().invoke(app, ["list", "plants", "x"])
    assert bad.exit_code == 2 and "TARGET: 'x' is not valid; allowed: none (list plants takes no TARGET)" in bad.output
