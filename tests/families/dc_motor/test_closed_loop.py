"""Algorithm 1 closed loop: timing, the baselines and MDE runs (short, and full ones that must tune)."""
import numpy as np
import pytest

from motorde.core.schema import resolve
from motorde.families.dc_motor import loop as dc_motor


def cfg(**over):
    c = resolve(dc_motor.SCHEMA, {})
    for dotted, val in over.items():
        sec, key = dotted.split("__")
        c[sec][key] = val
    return c


def test_oracle_is_stable_with_current_timing():
    r = dc_motor.closed_loop(cfg(), "oracle", None, 0, 1)
    assert not r.row["diverged"]
    # perfect knowledge leaves only the Euler/ZOH discretisation error: well under 0.01 rad/s mean
    assert r.row["mean_abs_error"] < 0.01


def test_literal_delayed_timing_destabilises_even_the_oracle():
    # Reading note 0: with one sample of delay the loop eigenvalue is ~1.25 > 1.
    r = dc_motor.closed_loop(cfg(controller__timing="delayed"), "oracle", None, 0, 1)
    assert r.row["diverged"]


def test_oracle_u_range_sets_the_default_bounds():
    r = dc_motor.closed_loop(cfg(), "oracle", None, 0, 1)
    c = cfg()
    assert c["controller"]["u_min"] <= r.row["u_min"] and r.row["u_max"] <= c["controller"]["u_max"]
    assert r.row["u_violations"] == 0


def test_window_count_and_evaluation_budget():
    c = cfg(plant__t_final=0.1, optimiser__G_max=3)
    r = dc_motor.closed_loop(c, "mde", {"name": "rand/1/bin", "F": 0.5, "K": 0.0}, 0, 1)
    n_windows = int(round((0.1 - 0.05) / 0.005))
    assert r.arrays["window_J1"].shape == (n_windows,)
    # NP initial + NP per generation, plus the memory re-evaluated at each window after the first
    base = n_windows * 25 * (1 + 3)
    assert base <= r.row["n_evaluations"] <= base + (n_windows - 1) * 200


@pytest.mark.parametrize("memory,rule", [(True, "lp"), (False, "lp"), (False, "min_j1")])
def test_short_mde_runs_are_finite(memory, rule):
    c = cfg(plant__t_final=0.25, memory__enabled=memory, decision__rule=rule,
            decision__set="archive" if memory else "population")
    r = dc_motor.closed_loop(c, "mde", {"name": "current-to-rand/1", "F": 0.5, "K": 0.4}, 3, 7)
    assert not r.row["diverged"] and np.isfinite(r.row["mean_abs_error"])
    assert np.isfinite(r.arrays["window_J1"]).all()


def test_same_seed_same_run_different_seed_different_run():
    c = cfg(plant__t_final=0.12)
    v = {"name": "rand/1/bin", "F": 0.5, "K": 0.0}
    a = dc_motor.closed_loop(c, "mde", v, 2, 11)
    b = dc_motor.closed_loop(c, "mde", v, 2, 11)
    d = dc_motor.closed_loop(c, "mde", v, 3, 11)
    np.testing.assert_array_equal(a.arrays["p_raw"], b.arrays["p_raw"])
    assert not np.array_equal(a.arrays["p_raw"], d.arrays["p_raw"])


def nominal_error() -> float:
    """Mean |e| of the controller left at Table 1's nominal p (no tuning): the bar to beat."""
    return dc_motor.closed_loop(cfg(), "nominal", None, 0, 1).row["mean_abs_error"]


@pytest.mark.parametrize("reevaluate", [True, False])
def test_full_runs_beat_the_untuned_controller_only_with_a_fresh_memory(reevaluate):
    # Full 3 s runs (numba engine). With the memory re-evaluated on each window (reading note 6)
    # the optimiser must do better than no tuning at all; with stale J the memory freezes on an
    # old estimate and the loop diverges (docs/reproduction.md: 5 of 5 runs).
    r = dc_motor.closed_loop(cfg(memory__reevaluate=reevaluate), "mde",
                             {"name": "best/1/bin", "F": 0.6, "K": 0.0}, 0, 20171029)
    if reevaluate:
        assert not r.row["diverged"] and r.row["mean_abs_error"] < 0.5 * nominal_error()
    else:
        assert r.row["diverged"] or r.row["mean_abs_error"] > nominal_error()


@pytest.mark.parametrize("dw, steps", [(0.05, 10), (0.03, 6)])
def test_the_window_is_dw_over_dt_steps(monkeypatch, dw, steps):
    """Each window problem is built on exactly n = dw / dt steps (DC Sec. II.C): the n inputs of
    those steps, the measured state at the window start and the n measured states after them,
    the latest ending at the current sample; the first is solved once n steps have passed."""
    recorded = []
    real = dc_motor.DCWindowProblem

    def recording(window, ctx, *args, **kw):
        recorded.append(window)
        return real(window, ctx, *args, **kw)

    monkeypatch.setattr(dc_motor, "DCWindowProblem", recording)
    c = cfg(plant__t_final=0.1, optimiser__G_max=1, optimiser__engine="numpy", window__dw=dw)
    r = dc_motor.closed_loop(c, "mde", {"name": "rand/1/bin", "F": 0.5, "K": 0.0}, 0, 1)
    n = int(round(0.1 / 0.005))
    assert len(recorded) == n - steps == r.arrays["window_J1"].shape[0]
    y, u = r.arrays["y"], r.arrays["u"]
    for i, w in enumerate(recorded):
        end = steps + 1 + i  # controller.timing current: the window ends at the newest sample
        assert w.u.shape == (steps,) and w.x_meas.shape == (steps, 3) and w.dt == 0.005
        np.testing.assert_array_equal(w.x_start, y[end - steps])
        np.testing.assert_array_equal(w.x_meas, y[end - steps + 1:end + 1])
        np.testing.assert_array_equal(w.u, u[end - steps:end])
    assert r.arrays["window_t"][0] == pytest.approx((steps + 1) * 0.005)
