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
