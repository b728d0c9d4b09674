"""An inverted pendulum for motorde's generic on-line family: plant ``pendulum``, controller
``pendulum_fl``.

The pendulum's angle theta is measured from upright; a motor applies the torque u:

    theta' = omega,   omega' = a1 sin(theta) - a2 omega + a3 u (+ a disturbance torque)

with a1 = g / l, a2 = b / (m l^2) (friction) and a3 = 1 / (m l^2). The controller estimates
p = (a1, a2, a3) on-line and cancels the dynamics it believes in (feedback linearisation):

    u = (-a1 sin(theta) + a2 omega + kp (r - theta) - kd omega) / a3

The true plant drifts: the friction grows by 10 % per second and at t = 2 s a load is picked
up (a3 drops by 30 %); a torque pulse pushes it between 3 and 3.2 s. The Jacobians in x and p
are derived from the sympy model by ``motorde.from_sympy``, which also generates the compiled
functions of the fast path; the law's compiled twin is written here.

The plugin also adds a report section, ``pendulum_tracking``: how far each variant's applied
estimate stayed from the true (a1, a2, a3), per parameter.
"""
from __future__ import annotations

import math

import numpy as np
import sympy as sp
from numba import njit

import motorde
from motorde.problems.online_window import from_sympy

__version__ = "0.1.0"

G, L, M, B = 9.81, 0.5, 0.5, 0.05
P_NOMINAL = (G / L, B / (M * L * L), 1.0 / (M * L * L))


def p_true(t: np.ndarray) -> np.ndarray:
    """The true (a1, a2, a3) at the sample times t: friction drift and the load at t = 2 s."""
    a1 = np.full(t.shape, P_NOMINAL[0])
    a2 = P_NOMINAL[1] * (1.0 + 0.1 * t)
    a3 = P_NOMINAL[2] * np.where(t >= 2.0, 0.7, 1.0)
    return np.stack([a1, a2, a3], axis=1)


def disturbance(t: np.ndarray) -> np.ndarray:
    """A torque pulse (as angular acceleration) between 3 and 3.2 s."""
    d = np.zeros((t.shape[0], 2))
    d[(t >= 3.0) & (t < 3.2), 1] = 2.0
    return d


theta, omega, u = sp.symbols("theta omega u")
a1, a2, a3 = sp.symbols("a1 a2 a3")
PLANT = from_sympy([theta, omega], [a1, a2, a3], u, [omega, a1 * sp.sin(theta) - a2 * omega + a3 * u],
                   p_true=p_true, p_nominal=P_NOMINAL, x0=(0.1, 0.0), output=0, disturbance=disturbance)


def law(t, x, r, P, gains):
    """u (N,) for each estimate P (N, 3) in the measured state x = (theta, omega)."""
    v = gains["kp"] * (r - x[0]) - gains["kd"] * x[1]
    # math.sin of the one measured angle: the C library's, as in law_jit (numpy's sin is chosen by CPU)
    return (-P[:, 0] * math.sin(x[0]) + P[:, 1] * x[1] + v) / P[:, 2]


@njit(cache=False, error_model="numpy")  # a candidate with a3 = 0 gives inf, as in numpy, not an exception
def law_jit(t, x, r, p, g):
    """``law`` for one estimate p (3,); g = (kp, kd)."""
    return (-p[0] * math.sin(x[0]) + p[1] * x[1] + g[0] * (r - x[0]) - g[1] * x[1]) / p[2]


def tracking_section(experiments, figures):
    """Per pendulum experiment, algorithm and variant: the median over the runs of the mean
    |p_applied - p_true| of each parameter, from the first full window on (the estimate is 0
    before it)."""
    import pandas as pd

    rows = []
    for name, exp in experiments.items():
        if exp.family != "online" or (exp.config.get("plant") or {}).get("name") != "pendulum":
            continue
        dw = float((exp.config.get("window") or {}).get("dw", 0.0))
        for (alg, var), runs in exp.runs.groupby(["algorithm", "variant"], sort=False):
            errs = []
            for _, row in runs.iterrows():
                arr = exp.load_arrays(row)
                if arr is not None:
                    after = np.asarray(arr["t"]) > dw
                    errs.append(np.abs(arr["p_applied"][after] - arr["p_true"][after]).mean(axis=0))
            if errs:
                med = np.median(np.vstack(errs), axis=0)
                rows.append({"experiment": name, "algorithm": alg, "variant": var, "runs": len(errs),
                             **{f"|{p} error|": v for p, v in zip(("a1", "a2", "a3"), med)}})
    if not rows:
        return None
    table = motorde.Table("pendulum_tracking", "Pendulum: the estimate's distance from the true parameters",
                          pd.DataFrame(rows), ["Median over the runs of the mean |p_applied - p_true| after the "
                                               "first window, per parameter (a1 = g/l, a2 = b/(m l^2), "
                                               "a3 = 1/(m l^2))."])
    return motorde.Section("Pendulum parameter tracking", ["Added by the pendulum_plugin example."], [table])


motorde.register_plant("pendulum", PLANT)
motorde.register_controller("pendulum_fl", law, gains={"kp": 100.0, "kd": 20.0}, jit=law_jit)
motorde.register_section("pendulum_tracking", tracking_section)
