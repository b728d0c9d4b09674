"""Exp 4 (NSGA-II, PSO): the numba-evaluated window problem against the numpy reference."""
from __future__ import annotations

import numpy as np
import pytest
import yaml

from motorde.core.problem import violation
from motorde.families.dc_motor import loop as dm
from motorde.runner.config import resolve_config
from motorde.problems.dc_window import ControlContext, DCWindowProblem, WindowData

LOWER = np.array([0.0, 0.0, 0.0, 0.0, 0.0, -150.0])
UPPER = np.array([2.0, 1200.0, 5.0, 100.0, 10.0, 150.0])


def _problem(engine: str, u_over_window: bool) -> DCWindowProblem:
    """A 10-step window near the operating point of the closed loop, with the filter on."""
    r = np.random.default_rng(7)
    n, dt = 10, 0.005
    x_start = np.array([0.3, 30.0, 1.5])
    x_meas = x_start + np.cumsum(r.normal(0, 0.2, (n, 3)), axis=0)
    window = WindowData(x_start, 20.0 + r.normal(0, 3.0, n), x_meas, dt)
    p_ref = np.array([0.98, 800.0, 1.2, 40.0, 2.5, 1.0])
    ctx = ControlContext(x=np.array([0.3, 52.0, 0.1]), x2_prev=51.9, p_true=p_ref, p_prev=p_ref * 0.99,
                         alpha=0.5, kp=34524.0, kd=368.0, w_ref=52.35, p1p6_sign=-1.0, acceleration="model",
                         dt=dt)
    if u_over_window:
        ctx.x_window = ctx.x + np.linspace(-0.02, 0.02, n)[:, None] * [1.0, 10.0, 1.0]
        ctx.x2_prev_window = ctx.x_window[:, 1] - 0.05
        ctx.p_true_window = np.tile(p_ref, (n, 1))
    return DCWindowProblem(window, ctx, LOWER, UPPER, 0.0, 36.0, "rectangle", engine=engine)


@pytest.mark.parametrize("u_over_window", [False, True])
def test_numba_window_problem_gives_numpy_J_and_G(u_over_window):
    r = np.random.default_rng(3)
    span = UPPER - LOWER
    # random candidates, some outside the box so g3/g4 are exercised, plus near-nominal rows
    X = LOWER - 0.1 * span + r.random((60, 6)) * 1.2 * span
    X[:20] = np.clip(np.array([0.98, 800.0, 1.2, 40.0, 2.5, 1.0]) * (1 + 0.02 * r.uniform(-1, 1, (20, 6))),
                     LOWER, UPPER)
    ref = _problem("numpy", u_over_window).evaluate(X)
    fast = _problem("numba", u_over_window).evaluate(X)
    assert np.isfinite(ref.J).all()
    np.testing.assert_allclose(fast.J, ref.J, rtol=1e-12, atol=0.0)
    np.testing.assert_allclose(fast.G, ref.G, rtol=1e-12, atol=0.0)
    groups = np.array([0, 1] + [2] * 6 + [3] * 6)
    feasible = violation(ref.G, groups, "magnitude", None, ref.J) == 0.0
    assert 0 < feasible.sum() < len(X)  # both outcomes occur, so G's sign is really compared


def test_numba_engine_counts_evaluations():
    p = _problem("numba", False)
    p.evaluate(np.tile(LOWER + 0.5 * (UPPER - LOWER), (7, 1)))
    assert p.n_evaluations == 7


def _exp4_cfg(engine: str) -> dict:
    with open("configs/exp4.yaml") as fh:
        raw = yaml.safe_load(fh)
    raw["plant"] = {**raw["plant"], "t_final": 0.3}  # 50 windows: seconds, not minutes
    cfg = resolve_config(raw)
    cfg["optimiser"]["engine"] = engine
    return cfg


def test_short_nsga2_run_same_error_on_both_engines():
    rows = {}
    for engine in ("numpy", "numba"):
        cfg = _exp4_cfg(engine)
        entry = next(a for a in cfg["algorithms"] if a["name"] == "nsga2")
        variant = {**entry["variants"][0], "params": entry.get("params", {})}
        rows[engine] = dm.closed_loop(cfg, "nsga2", variant, 0, cfg["base_seed"]).row
    assert np.isfinite(rows["numpy"]["mean_abs_error"])
    assert rows["numba"]["mean_abs_error"] == pytest.approx(rows["numpy"]["mean_abs_error"], rel=1e-9, abs=0.0)


def _objective_sets(n_cases: int = 300):
    """Random objective matrices with ties, NaN and inf, the cases the rankings must survive."""
    r = np.random.default_rng(11)
    for _ in range(n_cases):
        n, m = int(r.integers(1, 60)), 2
        J = r.random((n, m))
        if r.random() < 0.5:
            J = np.round(J * 4) / 4  # many exact ties and duplicates
        if r.random() < 0.3:
            J[r.integers(0, n), r.integers(0, m)] = np.nan
        if r.random() < 0.2:
            J[r.integers(0, n), 0] = np.inf
        yield J, r.integers(0, 4, n)


def test_numba_nondominated_rank_equals_numpy_sort():
    from motorde.kernels.moo_kernels import nondominated_rank
    from motorde.optimisers.pareto import nondominated_sort
    for J, _ in _objective_sets():
        assert np.array_equal(nondominated_rank(J), nondominated_sort(J))


def test_numba_crowding_distance_is_bit_identical():
    from motorde.optimisers.nsga2 import crowding_distance
    for J, rank in _objective_sets():
        assert np.array_equal(crowding_distance(J, rank, "numba"), crowding_distance(J, rank, "numpy"))
