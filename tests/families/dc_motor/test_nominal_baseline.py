"""The ``nominal`` baseline: DC eq. 2 with Table 1's nominal parameters, no optimisation.

Checked against an independent simulation: the plant of DC eq. 1 with the drifting p(t) of
Table 1 integrated exactly between samples by solve_ivp (DOP853, rtol 1e-10), the input held
over each sample (Algorithm 1: 20 V while t < dw, then u(t+dt) from the state measured at
t + dt), the control law written out below. The loop's explicit Euler step differs from that
by the discretisation error, which the oracle bounds at 0.005 rad/s of mean error; we allow
0.01 rad/s. The issue quotes about 0.87 rad/s.
"""
import numpy as np
from scipy.integrate import solve_ivp

from motorde.core.schema import resolve
from motorde.families.dc_motor import loop as dc_motor
from motorde.plants.dc_motor import nominal_parameters, true_parameters

KP, KD, WR, DT = 34524.0, 368.0, 52.35, 0.005


def reference_mean_error() -> float:
    q = nominal_parameters()

    def f(t, x, u):
        p = true_parameters(t)
        return [x[1], -p[0] * x[1] + p[1] * x[2] - p[5], -p[2] * x[1] - p[3] * x[2] + p[4] * u]

    n, nw = 600, 10
    x = np.zeros((n + 1, 3))
    u = 20.0
    for k in range(n):
        x[k + 1] = solve_ivp(f, (k * DT, (k + 1) * DT), x[k], args=(u,), method="DOP853", rtol=1e-10,
                             atol=1e-10).y[:, -1]
        if k >= nw:
            x2, x3 = x[k + 1, 1], x[k + 1, 2]
            acc = -q[0] * x2 + q[1] * x3 - q[5]
            u = ((KP * (WR - x2) - KD * acc + q[0] * q[1] * x3 - q[0] ** 2 * x2 - q[0] * q[5]) / (q[1] * q[4])
                 + q[2] * x2 / q[4] + q[3] * x3 / q[4])
    return float(np.abs(WR - x[20:, 1]).mean())     # t in [0.1, 3] s


def test_nominal_baseline_matches_an_exact_zoh_simulation():
    r = dc_motor.closed_loop(resolve(dc_motor.SCHEMA, {}), "nominal", None, 0, 1)
    ref = reference_mean_error()
    assert abs(r.row["mean_abs_error"] - ref) < 0.01
    assert 0.8 < ref < 0.95                               # the "about 0.87 rad/s"
    assert (r.arrays["p_applied"][11:] == nominal_parameters()).all()
    assert r.row["n_evaluations"] == 0 and np.isnan(r.row["mean_nds"])
