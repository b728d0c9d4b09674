"""Goal attainment, CVT eqs. (24)-(25), solved by SQP with BFGS updates (scipy SLSQP).

    min_{p, lambda} lambda  s.t.  g(p) <= 0,  Phi_i(p)/W_i - w_i lambda - Phi_i^d <= 0.

Variables are scaled to the box, v = (p - lower)/(upper - lower), because p mixes teeth
(~30) and metres (~0.002) and SLSQP's line search and BFGS update are not scale-invariant.
Constraint rows are divided by CONSTRAINT_SCALE for the same reason. Gradients of Phi come
from the sensitivity equations, CVT eqs. (28)-(29) (:meth:`CVTProblem.gradient`); those of g are
analytic.

Outcome (docs/reproduction-cvt.md, "converged / diverged", fixed before any run):
  converged  SLSQP exit mode 0 ("Optimization terminated successfully") AND the final p
             satisfies every g_k <= tol_feas * scale_k and both goal constraints within
             tol_feas, with finite objectives;
  diverged   anything else: iteration limit, line-search failure, incompatible constraints,
             non-finite simulation, or a "successful" exit at an infeasible point.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from motorde.problems.cvt import CONSTRAINT_SCALE, CVTProblem, constraint_jacobian, constraints


@dataclass
class GAResult:
    """One SQP run: final design p (6,), [Phi1, Phi2] raw, lambda, outcome."""

    p: np.ndarray
    phi: np.ndarray
    lam: float
    converged: bool
    status: int
    message: str
    iterations: int
    n_simulations: int
    max_violation: float
    wall_seconds: float


class _Cache:
    """Objectives and gradients at the last evaluated p (SLSQP asks for f, g, jac separately)."""

    def __init__(self, problem: CVTProblem):
        self.problem = problem
        self.key: bytes | None = None
        self.gkey: bytes | None = None
        self.n_sim = 0

    def phi(self, p: np.ndarray) -> np.ndarray:
        k = p.tobytes()
        if k != self.key:
            self.key, self._phi = k, self.problem.objectives(p[None, :])[0]
            self.n_sim += 1
        return self._phi

    def grad(self, p: np.ndarray) -> np.ndarray:
        k = p.tobytes()
        if k != self.gkey:
            self.gkey, self._grad = k, self.problem.gradient(p)
            self.n_sim += 6
        return self._grad


def _finite_or(x: np.ndarray, big: float = 1e6) -> np.ndarray:
    return np.where(np.isfinite(x), x, big)


def _solve(problem: CVTProblem, p0: np.ndarray, objective: str, weights: np.ndarray | None,
           goals: np.ndarray, maxiter: int, ftol: float, tol_feas: float) -> GAResult:
    """objective: "goal" (CVT eqs. 24-25) or "phi1"/"phi2" (single-objective optima giving W)."""
    lo, hi = problem.lower, problem.upper
    span = hi - lo
    cache = _Cache(problem)
    sc = CONSTRAINT_SCALE
    to_p = lambda v: lo + v[:6] * span  # noqa: E731
    t0 = time.perf_counter()

    def g_box(v):  # -g/scale >= 0 (SLSQP convention)
        return -constraints(to_p(v)[None, :], problem.params.r_c)[0] / sc

    def g_box_jac(v):
        J = -constraint_jacobian(to_p(v)) / sc[:, None] * span[None, :]
        return np.hstack([J, np.zeros((J.shape[0], v.size - 6))])

    cons = [{"type": "ineq", "fun": g_box, "jac": g_box_jac}]
    v0 = np.clip((np.asarray(p0, float) - lo) / span, 0.0, 1.0)
    if objective == "goal":
        w = np.asarray(weights, float)
        phi0 = _finite_or(cache.phi(to_p(v0)))
        lam0 = float(np.max((phi0 - goals) / w))
        v0 = np.append(v0, lam0)

        def goal_c(v):
            return _finite_or(-(cache.phi(to_p(v)) - w * v[6] - goals))

        def goal_jac(v):
            G = cache.grad(to_p(v)) * span[None, :]
            return np.hstack([-_finite_or(G, 0.0), w[:, None]])

        cons.append({"type": "ineq", "fun": goal_c, "jac": goal_jac})
        fun = lambda v: v[6]  # noqa: E731
        jac = lambda v: np.r_[np.zeros(6), 1.0]  # noqa: E731
        bounds = [(0.0, 1.0)] * 6 + [(None, None)]
    else:
        k = 0 if objective == "phi1" else 1
        s0 = max(abs(float(_finite_or(cache.phi(to_p(v0)))[k])), 1e-12)  # objective scale ~1
        fun = lambda v: float(_finite_or(cache.phi(to_p(v)))[k]) / s0  # noqa: E731
        jac = lambda v: _finite_or(cache.grad(to_p(v))[k] * span, 0.0) / s0  # noqa: E731
        bounds = [(0.0, 1.0)] * 6
    res = minimize(fun, v0, jac=jac, method="SLSQP", bounds=bounds, constraints=cons,
                   options={"maxiter": maxiter, "ftol": ftol})
    p = to_p(res.x)
    phi = problem.objectives(p[None, :])[0]
    cache.n_sim += 1
    g = constraints(p[None, :], problem.params.r_c)[0] / sc
    viol = float(np.max(np.maximum(g, 0.0)))
    lam = float(res.x[6]) if objective == "goal" else float("nan")
    if objective == "goal" and np.all(np.isfinite(phi)):
        viol = max(viol, float(np.max(np.maximum(phi - np.asarray(weights) * lam - goals, 0.0))))
    ok = bool(res.status == 0 and np.all(np.isfinite(phi)) and viol <= tol_feas)
    raw = phi * problem.W if problem.normalised else phi
    return GAResult(p, raw, lam, ok, int(res.status), str(res.message), int(res.nit), cache.n_sim, viol,
                    time.perf_counter() - t0)


def goal_attainment(problem: CVTProblem, p0: np.ndarray, weights: np.ndarray,
                    goals: np.ndarray = np.ones(2), maxiter: int = 100, ftol: float = 1e-8,
                    tol_feas: float = 1e-6) -> GAResult:
    """CVT eqs. (24)-(25) from start p0 (6,) with scattering vector ``weights`` (2,).

    ``problem`` must be ``normalised`` (goals Phi^d = [1, 1] live in W-normalised space).
    """
    if not problem.normalised:
        raise ValueError("goal attainment needs a normalised problem (goals are in Phi/W units)")
    return _solve(problem, p0, "goal", weights, np.asarray(goals, float), maxiter, ftol, tol_feas)


def single_objective(problem: CVTProblem, p0: np.ndarray, which: str, maxiter: int = 100,
                     ftol: float = 1e-10, tol_feas: float = 1e-6) -> GAResult:
    """min Phi_which subject to g <= 0 by SLSQP (Table I's p1, p2, which give W)."""
    return _solve(problem, p0, which, None, np.ones(2), maxiter, ftol, tol_feas)
