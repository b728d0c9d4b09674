"""plant.clip_u and window.constraint_u (reading note 3) as the closed loop wires them.

clip_u: the plant integrates DC eq. 1 with u clipped to [u_min, u_max] (true) or with the
commanded u (false); checked step by step on the oracle loop with u_max = 25 V, below the
29 V the oracle commands after the load step. constraint_u: the window problem's control
context carries DC eq. 28's state (applied) or none (raw: g1/g2 on the raw candidate).
"""
import numpy as np
import pytest

from motorde.core.schema import resolve
from motorde.families.dc_motor import loop as dc_motor
from motorde.plants.dc_motor import euler_step


@pytest.mark.parametrize("clip", [True, False])
def test_plant_sees_the_clipped_or_the_commanded_input(clip):
    cfg = resolve(dc_motor.SCHEMA, {"plant": {"clip_u": clip}, "controller": {"u_max": 25.0}})
    r = dc_motor.closed_loop(cfg, "oracle", None, 0, 1)
    x, u, p = r.arrays["x"], r.arrays["u"], r.arrays["p_true"]
    assert (u > 25.0).any()
    for k in range(len(u) - 1):
        uk = min(max(u[k], 0.0), 25.0) if clip else u[k]
        assert np.array_equal(x[k + 1], euler_step(x[k], uk, p[k], 0.005)), k


@pytest.mark.parametrize("reading", ["applied", "raw"])
def test_window_problem_gets_the_filter_state_or_none(reading, monkeypatch):
    seen = []
    real = dc_motor.DCWindowProblem

    def recording(window, ctx, *a, **kw):
        seen.append(None if ctx.p_prev is None else ctx.p_prev.copy())
        return real(window, ctx, *a, **kw)

    monkeypatch.setattr(dc_motor, "DCWindowProblem", recording)
    cfg = resolve(dc_motor.SCHEMA, {"plant": {"t_final": 0.11}, "optimiser": {"NP": 6, "G_max": 2, "engine": "numpy"},
                                    "window": {"constraint_u": reading}})
    r = dc_motor.closed_loop(cfg, "mde", {"name": "rand/1/bin", "F": 0.5, "K": 0.0}, 0, 1)
    assert seen[0] is None                      # filter.init first: no state at the first window
    for i, prev in enumerate(seen[1:], start=1):
        if reading == "raw":
            assert prev is None
        else:                                   # filter.kind ema: the previous applied p_bar
            assert np.array_equal(prev, r.arrays["p_applied"][10 + i])
