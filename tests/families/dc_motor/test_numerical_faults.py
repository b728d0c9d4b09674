"""NaN/inf in a candidate's simulation makes it infeasible (no crash, no warnings); a diverged
closed loop is recorded diverged=true, kept in runs.csv, and reported by `motorde run`."""
from __future__ import annotations

import warnings

import numpy as np

from motorde.core.problem import evaluate_population
from motorde.families.dc_motor import loop as dc_motor
from motorde.runner.config import resolve_config
from motorde.problems.dc_window import ControlContext, DCWindowProblem, WindowData
from tests.helpers import read_runs, run_cli, small_raw, write_config


def _problem():
    dt, n = 0.005, 10
    x = np.column_stack([np.linspace(0, 0.1, n + 1), np.linspace(40, 50, n + 1), np.full(n + 1, 1.5)])
    window = WindowData(x[0], np.full(n, 20.0), x[1:], dt)
    ctx = ControlContext(x=x[-1], x2_prev=x[-2, 1], p_true=np.array([1, 1000, 1, 50, 5, 0.0]), p_prev=None,
                         alpha=0.5, kp=34524.0, kd=368.0, w_ref=52.35, p1p6_sign=-1.0, acceleration="model", dt=dt)
    lo, hi = np.array([0, 0, 0, 0, 0, -150.0]), np.array([2, 1200, 5, 100, 10, 150.0])
    return DCWindowProblem(window, ctx, lo, hi, 0.0, 36.0)


def test_non_finite_candidates_are_infeasible_without_warnings():
    problem = _problem()
    X = np.array([[1.0, 1000.0, 1.0, 50.0, 5.0, 0.0],         # ordinary
                  [1e300, 1e300, 1e300, 1e300, 1e300, 1e300],  # overflows to inf inside the Euler loop
                  [np.nan, 1000.0, 1.0, 50.0, 5.0, 0.0],       # NaN parameter
                  [np.inf, -np.inf, 1.0, 50.0, 5.0, 0.0],      # inf - inf -> NaN
                  [1.0, 1e308, 1.0, 1e308, 5.0, 0.0]])         # overflow in the sensitivities
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        pop = evaluate_population(problem, X, "count")
        mag = evaluate_population(problem, X, "magnitude")
    assert not pop.feasible[1:].any() and not mag.feasible[1:].any()
    assert (pop.violation[1:] == 4).all()          # every constraint group counted violated
    assert np.isinf(mag.violation[1:]).all()
    assert np.isfinite(pop.J[0]).all()


def test_run_whose_candidates_all_blow_up_finishes_quietly():
    raw = small_raw("huge", bounds={"p_min": [-1e200] * 6, "p_max": [1e200] * 6})
    cfg = resolve_config(raw)
    variant = cfg["algorithms"][0]["variants"][0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = dc_motor.closed_loop(cfg, "mde", variant, 0, cfg["base_seed"])
    assert isinstance(res.row["diverged"], bool)
    assert res.row["diverged"] or np.isfinite(res.row["mean_abs_error"])


def test_diverged_run_is_recorded_and_kept(tmp_path):
    cfg = write_config(tmp_path / "div.yaml", small_raw("div", seeds=2, t_final=0.3, controller={"kp": -34524.0}))
    proc = run_cli("run", cfg, "--out", tmp_path, "--quiet")
    assert proc.returncode == 0, proc.stderr
    assert "RuntimeWarning" not in proc.stderr and "Traceback" not in proc.stderr
    df = read_runs(tmp_path / "div" / "runs.csv")
    assert len(df) == 3                                   # diverged runs are kept, not dropped
    n = int(df["diverged"].sum())
    assert n >= 1 and df.loc[df["algorithm"] == "oracle", "diverged"].all()
    assert proc.stderr.count("warning:") == 1 and f"{n} run(s) diverged" in proc.stderr
    assert np.isinf(df.loc[df["diverged"], "mean_abs_error"]).all()


def test_diverged_definition_threshold():
    """|w_r - x2| above metrics.diverge_abs_error counts as diverged even with finite states."""
    cfg = resolve_config(small_raw("thr", metrics={"diverge_abs_error": 1.0}))
    res = dc_motor.closed_loop(cfg, "oracle", None, 0, cfg["base_seed"])
    assert res.row["diverged"] and res.row["mean_abs_error"] == float("inf")
    assert np.isfinite(res.arrays["x"]).any(axis=1).sum() < len(res.arrays["t"])  # stopped early


def test_divergence_before_the_first_window_is_quiet():
    cfg = resolve_config(small_raw("early", t_final=0.3, plant={"u_initial": 3000.0}))
    variant = cfg["algorithms"][0]["variants"][0]
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = dc_motor.closed_loop(cfg, "mde", variant, 0, cfg["base_seed"])
    assert res.row["diverged"]
