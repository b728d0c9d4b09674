"""`motorde list configs|algorithms|variants|runs` and `motorde show RUN_ID`."""
import json
from pathlib import Path

import pandas as pd
from typer.testing import CliRunner

from motorde_cli.main import app

ROOT = Path(__file__).resolve().parents[2]
RESULTS = ROOT / "results"


def _json(*args):
    res = CliRunner().invoke(app, [*args, "--format", "json"])
    assert res.exit_code == 0, res.output
    return json.loads(res.stdout)


def test_list():
    configs = {Path(r["config"]).name: r for r in _json("list", "configs", str(ROOT / "configs"))}
    assert configs["exp1.yaml"]["experiment"] == "exp1" and configs["cvt_mde.yaml"]["family"] == "cvt"
    algs = {(r["family"], r["algorithm"]) for r in _json("list", "algorithms")}
    assert {("dc_motor", "oracle"), ("dc_motor", "pso"), ("cvt", "goal_attainment")} <= algs
    de = {r["variant"]: r["uses K"] for r in _json("list", "variants")}
    assert de["current-to-rand/1"] is True and de["rand/1/bin"] is False and len(de) == 9
    exp1 = {r["variant"]: r for r in _json("list", "variants", str(ROOT / "configs/exp1.yaml"))}
    assert exp1["current-to-rand/1"]["K"] == 0.4 and exp1["oracle"]["runs"] == 1 and exp1["rand/1/bin"]["runs"] == 30
    runs = _json("list", "runs", str(RESULTS))
    assert len([r for r in runs if r["experiment"] == "exp1"]) == len(pd.read_csv(RESULTS / "exp1" / "runs.csv"))
    assert CliRunner().invoke(app, ["list", "widgets"]).exit_code == 2


def test_show():
    row = pd.read_csv(RESULTS / "exp2" / "runs.csv").iloc[4]
    run_id = f"mde__{row['variant'].replace('/', '-')}__s{row['seed']:03d}__{row['run_key'][:12]}"
    rec = _json("show", run_id, str(RESULTS))
    assert rec["experiment"] == "exp2" and rec["seed"] == row["seed"]
    assert rec["summary"]["mean_abs_error"] == row["mean_abs_error"]
    assert rec["provenance"]["run_key"] == row["run_key"]
    # a prefix shared by exp1-exp3 is ambiguous; EXPERIMENT/prefix picks one
    amb = CliRunner().invoke(app, ["show", run_id[:-13], str(RESULTS)])
    assert amb.exit_code == 2 and "runs match" in amb.stderr and "exp1/" in amb.stderr
    assert _json("show", "exp2/" + run_id[:-13], str(RESULTS))["run_id"] == run_id
    missing = CliRunner().invoke(app, ["show", "nope", str(RESULTS)])
    assert missing.exit_code == 2 and "no such run" in missing.stderr


def test_list_configs_reads_each_files_family():
    configs = {Path(r["config"]).as_posix().split("configs/")[-1]: r for r in _json("list", "configs", str(ROOT / "configs"))}
    assert configs["readings/cvt-matlab-2007.yaml"]["family"] == "reading overlay (cvt)"   # was labelled dc_motor
    assert configs["readings/survival-j1.yaml"]["family"] == "reading overlay (dc_motor)"
    assert configs["readings/survival-j1.yaml"]["description"]                           # its `about:` line
    assert configs["readings/study.yaml"]["family"] == "reading study"
    assert configs["cvt_calibration.yaml"]["family"] == "cvt calibration"


def test_did_you_mean_and_show_suggests_only_close_ids():
    res = CliRunner().invoke(app, ["list", "config"])
    assert res.exit_code == 2 and "did you mean 'configs'" in res.stderr
    row = pd.read_csv(RESULTS / "exp2" / "runs.csv").iloc[4]
    typo = f"exp2/mde__{row['variant'].replace('/', '-')[:-1]}__s{row['seed']:03d}"  # the variant's last letter dropped
    near = CliRunner().invoke(app, ["show", typo, str(RESULTS)])
    assert near.exit_code == 2 and "did you mean exp2/mde__" in near.stderr
    far = CliRunner().invoke(app, ["show", "zzz", str(RESULTS)])
    assert far.exit_code == 2 and "did you mean" not in far.stderr and "goal_attainment" not in far.stderr


def test_list_families_plants_and_controllers_say_who_registered_them():
    from motorde.problems import online_window as ow
    from tests.problems.test_online_window import law, law_jit, oscillator

    fams = {r["family"]: r for r in _json("list", "families")}
    assert {"dc_motor", "cvt", "benchmarks", "online"} <= set(fams)
    assert fams["online"]["registered by"] == "motorde" and fams["online"]["module"] == "motorde.families.online.family"
    ow.register_plant("ls_osc", oscillator(state_names=("pos", "vel")))
    ow.register_controller("ls_law", law, gains={"k": 3.0}, jit=law_jit)
    try:
        plants = {r["plant"]: r for r in _json("list", "plants")}
        assert plants["ls_osc"] == {"plant": "ls_osc", "states": "pos, vel", "parameters": "3", "fast path": True,
                                    "registered by": "__main__"}
        ctls = {r["controller"]: r for r in _json("list", "controllers")}
        assert ctls["ls_law"]["gains"] == "k=3" and ctls["ls_law"]["fast path"] is True
    finally:
        del ow.PLANTS["ls_osc"], ow.CONTROLLERS["ls_law"]
    bad = CliRunner().invoke(app, ["list", "plants", "x"])
    assert bad.exit_code == 2 and "TARGET: 'x' is not valid; allowed: none (list plants takes no TARGET)" in bad.output
