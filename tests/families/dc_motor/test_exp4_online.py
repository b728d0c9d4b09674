"""Experiment 4: NSGA-II and PSO driving the on-line DC-motor loop (shortened horizon)."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from motorde.core.errors import ConfigError
from motorde.runner.config import resolve_config
from motorde.runner.runner import run_experiment

T_FINAL = 0.3  # 50 windows instead of 590: the loop, not the reproduction, is under test


def _raw(**plant):
    with open("configs/exp4.yaml") as fh:
        raw = yaml.safe_load(fh)
    raw["plant"] = {**raw["plant"], "t_final": T_FINAL, **plant}
    return raw


@pytest.fixture(scope="module")
def frame(tmp_path_factory):
    out = tmp_path_factory.mktemp("exp4")
    report = run_experiment(_raw(), out=str(out), seeds=1, backend="sequential")
    return report.frame, report.out_dir


def test_exp4_config_is_nsga2_and_pso_without_memory():
    cfg = resolve_config(_raw())
    assert [a["name"] for a in cfg["algorithms"]] == ["nsga2", "pso"]
    assert cfg["memory"]["enabled"] is False and cfg["decision"]["rule"] == "lp"
    assert cfg["optimiser"]["NP"] == 25 and cfg["optimiser"]["G_max"] == 50 and cfg["seeds"] == 30


def test_rows_for_both_algorithms_with_finite_errors(frame):
    df, _ = frame
    assert sorted(df["algorithm"]) == ["nsga2", "pso"]
    assert np.isfinite(df["mean_abs_error"]).all() and not df["diverged"].any()


def test_same_budget_as_mde(frame):
    # every window: NP initial + NP per generation, the budget of MDE
    df, _ = frame
    n_windows = round((T_FINAL - 0.05) / 0.005)
    assert (df["n_evaluations"] == n_windows * 25 * (1 + 50)).all()


def test_u_violations_counts_control_steps_outside_bounds(frame):
    df, out_dir = frame
    for _, row in df.iterrows():
        slug = row["variant"]
        path = next((out_dir / "runs").glob(f"{row['algorithm']}__{slug}__s000__*.npz"))
        u = np.load(path)["u"]
        nw = round(0.05 / 0.005)
        uk = u[nw + 1:]
        expected = int(((uk > 36.0) | (uk < 0.0)).sum())
        assert row["u_violations"] == expected


def test_bad_params_give_one_line_config_error():
    raw = _raw()
    raw["algorithms"] = [{"name": "nsga2", "params": {"p_c": 1.5}}]
    with pytest.raises(ConfigError, match=r"algorithms\[0\]\.params\.p_c"):
        resolve_config(raw)
    raw["algorithms"] = [{"name": "pso", "params": {"chii": 0.7}}]
    with pytest.raises(ConfigError, match="did you mean 'chi'"):
        resolve_config(raw)


def test_readings_added_later_keep_the_stored_run_keys_and_other_values_change_them():
    """optimiser.dir_order and the NSGA-II / PSO params of Exp 4's readings are not hashed at their
    defaults (dc_motor_family.LATE_OPTIONS, LATE_PARAMS): the committed runs keep their keys;
    any other value, or the default spelt out, is as the file says."""
    import pandas as pd

    from motorde.runner.runner import expand, prepare

    for e in ("exp1", "exp4"):
        stored = set(pd.read_csv(f"results/{e}/runs.csv")["run_key"])
        keys = {s.key for s in expand(prepare(f"configs/{e}.yaml"))}
        assert keys == stored, e
    keys = {s.key for s in expand(prepare("configs/exp4.yaml"))}
    spelt = {s.key for s in expand(prepare("configs/exp4.yaml", sets=[
        "algorithms[1].params.form=constriction", "algorithms[0].params.constraint_handling=constrained_domination",
        "optimiser.dir_order=ranking"]))}
    assert spelt == keys
    for item in ("algorithms[0].params.constraint_handling=feasibility_rules", "algorithms[1].params.form=inertia",
                 "algorithms[1].params.topology=ring", "algorithms[1].params.leader=best",
                 "algorithms[1].params.w_start=0.8", "algorithms[1].params.constraint_handling=constrained_domination"):
        changed = {s.key for s in expand(prepare("configs/exp4.yaml", sets=[item]))}
        assert len(changed & keys) == len(keys) // 2, item   # one algorithm's 30 runs change, the other's stay
    assert not ({s.key for s in expand(prepare("configs/exp1.yaml", sets=["optimiser.dir_order=draw"]))}
                & set(pd.read_csv("results/exp1/runs.csv")["run_key"]))
