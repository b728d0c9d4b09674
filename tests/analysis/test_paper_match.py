"""Paper tables only for experiments whose settings are the shipped paper config's: the resolved
settings are compared key by key (execution keys such as seeds aside), or, without a resolved
config, the runs' config_hash; the shipped config then stands in for the git-ignored file."""
import shutil
from pathlib import Path

import pandas as pd
import yaml

from motorde.analysis.results import load_results, settings_diff
from motorde.runner.config import load_yaml, resolve_config

ROOT = Path(__file__).resolve().parents[2]


def _copy(tmp: Path, name: str) -> Path:
    d = tmp / name
    d.mkdir(parents=True)
    shutil.copy(ROOT / "results" / name / "runs.csv", d / "runs.csv")
    return d


def test_committed_runs_match_without_resolved_config(tmp_path):
    for name in ("exp1", "cvt_mde"):
        _copy(tmp_path, name)
    exps = load_results(tmp_path)
    assert exps["exp1"].paper_match() == (True, "")
    assert exps["cvt_mde"].family == "cvt" and exps["cvt_mde"].config["model"]["rho"] == 1000.0
    assert exps["exp1"].config_source.startswith("configs/exp1.yaml")


def test_changed_settings_are_named(tmp_path):
    d = _copy(tmp_path, "exp1")
    cfg = resolve_config(load_yaml(ROOT / "configs" / "exp1.yaml"))
    cfg["seeds"] = 3                      # an execution key: not a difference
    cfg["optimiser"]["NP"] = 40
    cfg["plant"]["t_final"] = 1.0
    (d / "resolved_config.yaml").write_text(yaml.safe_dump(cfg))
    ok, why = load_results(tmp_path)["exp1"].paper_match()
    assert not ok and "optimiser.NP" in why and "plant.t_final" in why and "seeds" not in why


def test_a_foreign_config_hash_does_not_stand_in(tmp_path):
    d = _copy(tmp_path, "exp2")
    runs = (d / "runs.csv").read_text()
    for h in set(pd.read_csv(d / "runs.csv", dtype={"config_hash": str})["config_hash"]):
        runs = runs.replace(h, "0" * len(h))  # every row now of a config that is not the shipped one
    (d / "runs.csv").write_text(runs)
    exp = load_results(tmp_path)["exp2"]
    assert exp.config == {"family": "dc_motor"} and not exp.paper_match()[0]


def test_settings_diff_ignores_execution_keys():
    a = {"seeds": 3, "jobs": 2, "out": "x", "optimiser": {"NP": 25, "CR": 0.8}}
    b = {"seeds": 30, "optimiser": {"NP": 25, "CR": 0.9, "added_later": 1}}
    assert settings_diff(a, b) == ["optimiser.CR"]  # an option the runs predate is no difference


def test_settings_diff_ignores_the_index_sampler():
    # the two samplers draw the same distribution (issue 26): runs of the old stream (argsort) are
    # the paper's experiment as much as the default's, and docs/reproduction.md section 8 compares them
    a = {"optimiser": {"NP": 25, "index_sampler": "argsort"}}
    b = {"optimiser": {"NP": 25, "index_sampler": "sequential"}}
    assert settings_diff(a, b) == []
    assert settings_diff({"optimiser": {"NP": 20, "index_sampler": "argsort"}}, b) == ["optimiser.NP"]
