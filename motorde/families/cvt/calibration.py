"""Calibration of the constants the CVT paper leaves out (reading note 1), from its own tables.

Fit rows: Table IV rows 1, 3, ..., 27 (1-based, "every other row", fixed before looking at
residuals); held-out rows: 2, 4, ..., 28; Table I's four designs are a loose check (m printed
to two significant figures). Unknowns q = [rho, r_c, r_s, mu, log10 J_eq] are bounded to
physically sensible ranges (r_c also by g8 feasibility of *all* 28 Table IV designs); the
discrete choice phi2_half is decided by the fit cost. Residuals are log(model / paper) of
Phi1 and Phi2, least squares (scipy.optimize.least_squares, trust-region reflective).
"""
from __future__ import annotations

import math
from dataclasses import dataclass

from typing import TYPE_CHECKING

import numpy as np

from motorde.core.schema import Field

if TYPE_CHECKING:
    from motorde.plants.cvt import CVTParams

PARAMS = ("rho", "r_c", "r_s", "mu", "log10_J_eq")

SCHEMA = {
    "dt": Field(float, 2.0e-3, "Integrator step (s).", low=1e-5, high=0.01),
    "x0_guess": Field(list, [3000.0, 0.22, 0.02, 0.05, -5.0], "Start of the fit, in PARAMS order.",
                      item=Field(float, 0.0), length=5),
    "lower": Field(list, [1000.0, None, 0.005, 0.0, -8.0], "Lower bounds; r_c null = the g8 limit of "
                   "Table IV + 0.5 mm.", item=Field(float, 0.0, nullable=True), length=5),
    "upper": Field(list, [8900.0, 0.5, 0.05, 0.3, -3.0], "Upper bounds.", item=Field(float, 0.0), length=5),
    "phi2_half": Field(list, [True, False], "Phi2 conventions to try.", item=Field(bool, True)),
    "fit_rows": Field(str, "odd", "Table IV rows (1-based) fitted: odd or even.", choices=("odd", "even")),
}


@dataclass
class CalibrationResult:
    """Fitted constants, the chosen convention and per-design residuals."""

    values: dict
    phi2_half: bool
    cost: float
    rows: list[dict]
    summary: dict


def table_designs(pub: dict) -> tuple[np.ndarray, np.ndarray, list[str], list[int]]:
    """All 32 published designs: X (32, 6), phi (32, 2), table label, 1-based row."""
    X = [r["p"] for r in pub["table_I"]] + [r["p"] for r in pub["table_IV"]]
    Y = [r["phi"] for r in pub["table_I"]] + [r["phi"] for r in pub["table_IV"]]
    tab = ["I"] * len(pub["table_I"]) + ["IV"] * len(pub["table_IV"])
    row = list(range(1, len(pub["table_I"]) + 1)) + list(range(1, len(pub["table_IV"]) + 1))
    return np.array(X, float), np.array(Y, float), tab, row


def r_c_min(X_iv: np.ndarray) -> float:
    """Smallest r_c for which g8 holds on every row of X_iv (N, 6)."""
    return float(0.02 + math.sqrt(2.0) * np.max(X_iv[:, 3] + X_iv[:, 0] * X_iv[:, 1]))


def params_of(q: np.ndarray, base: CVTParams, phi2_half: bool) -> CVTParams:
    return base.with_(rho=float(q[0]), r_c=float(q[1]), r_s=float(q[2]), mu=float(q[3]),
                      J_eq=float(10.0 ** q[4]), phi2_half=phi2_half)


def calibrate(pub: dict, settings: dict, base: CVTParams | None = None) -> CalibrationResult:
    """Fit on half of Table IV, validate on the other half and Table I (see module doc)."""
    # Deferred: `motorde validate` imports this module for resolve_calibration_config,
    # and scipy.optimize with the CVT kernels would add ~0.7 s to each such start.
    from scipy.optimize import least_squares

    from motorde.plants.cvt import CVTParams, simulate
    from motorde.problems.cvt import constraints

    base = base or CVTParams()
    base = base.with_(dt=settings["dt"])
    X, Y, tab, row = table_designs(pub)
    iv = np.array([t == "IV" for t in tab])
    parity = 1 if settings["fit_rows"] == "odd" else 0
    fit = iv & (np.array(row) % 2 == parity)
    lo = [v for v in settings["lower"]]
    if lo[1] is None:
        lo[1] = r_c_min(X[iv]) + 5e-4
    lo, hi = np.array(lo, float), np.array(settings["upper"], float)
    q0 = np.clip(np.array(settings["x0_guess"], float), lo, hi)
    best = None
    for half in settings["phi2_half"]:
        def res(q):
            J = simulate(X[fit], params_of(q, base, half))
            r = np.log(J / Y[fit])
            return np.where(np.isfinite(r), r, 10.0).ravel()

        sol = least_squares(res, q0, bounds=(lo, hi), x_scale=np.maximum(hi - lo, 1e-9) / 10, diff_step=1e-3)
        if best is None or sol.cost < best[0]:
            best = (sol.cost, sol.x, half)
    cost, q, half = best
    P = params_of(q, base, half)
    J = simulate(X, P)
    G = constraints(X, P.r_c)
    rows = []
    for k in range(X.shape[0]):
        role = "fit" if fit[k] else ("held_out" if iv[k] else "check")
        rows.append({"table": tab[k], "row": row[k], "role": role, **dict(zip(("N", "m", "h", "e_max", "Kp", "KI"),
                     map(float, X[k]))), "phi1_paper": Y[k, 0], "phi2_paper": Y[k, 1],
                     "phi1_model": float(J[k, 0]), "phi2_model": float(J[k, 1]),
                     "rel_err_phi1": float(J[k, 0] / Y[k, 0] - 1), "rel_err_phi2": float(J[k, 1] / Y[k, 1] - 1),
                     "feasible": bool((G[k] <= 0).all()),
                     "violated": ",".join(f"g{j + 1}" for j in np.flatnonzero(G[k] > 0))})
    held = ~fit & iv
    E = np.abs(J / Y - 1)
    summary = {"median_abs_rel_err_phi1_held_out": float(np.median(E[held, 0])),
               "median_abs_rel_err_phi2_held_out": float(np.median(E[held, 1])),
               "max_abs_rel_err_phi1_held_out": float(np.max(E[held, 0])),
               "max_abs_rel_err_phi2_held_out": float(np.max(E[held, 1])),
               "median_abs_rel_err_phi1_fit": float(np.median(E[fit, 0])),
               "median_abs_rel_err_phi2_fit": float(np.median(E[fit, 1])),
               "table_IV_all_feasible": bool(all(r["feasible"] for r in rows if r["table"] == "IV")),
               "at_bounds": [n for n, v, a, b in zip(PARAMS, q, lo, hi) if abs(v - a) < 1e-6 * max(1, abs(a))
                             or abs(v - b) < 1e-6 * max(1, abs(b))],
               "bounds_lower": lo.tolist(), "bounds_upper": hi.tolist()}
    values = {"rho": float(q[0]), "r_c": float(q[1]), "r_s": float(q[2]), "mu": float(q[3]),
              "J_eq": float(10.0 ** q[4])}
    return CalibrationResult(values, bool(half), float(cost), rows, summary)


def resolve_calibration_config(raw: dict) -> dict:
    """Validate a `motorde calibrate` config; raises ConfigError naming the field."""
    from motorde.core.schema import Field, resolve

    schema = {"experiment": Field(str, "cvt_calibration", "Name."), "description": Field(str, "", "Free text."),
              "out": Field(str, "results", "Results directory."), "calibration": SCHEMA}
    return resolve(schema, raw)
