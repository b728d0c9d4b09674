"""Goal attainment, CVT eqs. (24)-(25), solved by SQP with BFGS updates (scipy SLSQP).

    min_{p, lambda} lambda  s.t.  g(p) <= 0,  Phi_i(p)/W_i - w_i lambda - Phi_i^d <= 0.

By default variables are scaled to the box, v = (p - lower)/(upper - lower), because p mixes
teeth (~30) and metres (~0.002) and SLSQP's line search and BFGS update are not scale-invariant.
Constraint rows are divided by CONSTRAINT_SCALE for the same reason. Gradients of Phi come
from the sensitivity equations, CVT eqs. (28)-(29) (:meth:`CVTProblem.gradient`); those of g are
analytic. :class:`SQPSettings` holds the other readings of a 2007 SQP run (no scaling, no box,
finite differences, Matlab's limits, an ODE failure ending the run).

Outcome (docs/reproduction-cvt.md, "converged / diverged", fixed before any run):
  converged  SLSQP exit mode 0 ("Optimization terminated successfully") AND the final p
             satisfies every g_k <= tol_feas * scale_k and both goal constraints within
             tol_feas, with finite objectives;
  diverged   anything else: iteration limit, line-search failure, incompatible constraints,
             non-finite simulation, or a "successful" exit at an infeasible point; under the
             readings also an ODE failure (status -1) or the evaluation limit (status -2).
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


ODE_FAILURE = ("penalise", "diverge")
GRADIENTS = ("sensitivity", "finite_difference")
SCALING = ("box", "none")
OBJECTIVE_SPACE = ("normalised", "printed")
# Matlab's forward-difference step bounds (optimset DiffMinChange, DiffMaxChange defaults)
FD_MIN_STEP, FD_MAX_STEP = 1e-8, 0.1


@dataclass(frozen=True)
class SQPSettings:
    """How the SQP run reads the paper (docs/reproduction-cvt.md, "SQP readings").

    ode_failure: ``penalise`` (a non-finite simulation becomes a large constraint value and a
      zero gradient; the line search backs off) or ``diverge`` (the first such iterate ends the
      run, the paper's "could not provide any result").
    gradients: ``sensitivity`` (CVT eqs. 28-29, jump terms of theta_R ignored) or
      ``finite_difference`` (forward differences with Matlab's step rule; they see the theta_R
      jumps).
    scaling: ``box`` (SLSQP on v = (p - lower)/(upper - lower)) or ``none`` (on p itself, as a
      2007 call on the raw design vector would run).
    max_evaluations: limit on objective evaluations (simulations of one design, finite
      differences included; Matlab's MaxFunEvals); reaching it ends the run as diverged.
    box_bounds: the design box as SQP bounds (True), or only g1..g9 (False: the paper states
      no box, so a 2007 run may have had none; designs outside it may not simulate).
    """

    maxiter: int = 100
    ftol: float = 1e-8
    tol_feas: float = 1e-6
    ode_failure: str = "penalise"
    gradients: str = "sensitivity"
    scaling: str = "box"
    max_evaluations: int | None = None
    box_bounds: bool = True


class _Stop(Exception):
    """Ends an SQP run early (ODE failure, evaluation limit): status and message for GAResult."""

    def __init__(self, status: int, message: str):
        super().__init__(message)
        self.status, self.message = status, message


class _Cache:
    """Objectives and gradients at the last evaluated p (SLSQP asks for f, g, jac separately)."""

    def __init__(self, problem: CVTProblem, settings: SQPSettings = SQPSettings()):
        self.problem = problem
        self.settings = settings
        self.key: bytes | None = None
        self.gkey: bytes | None = None
        self.n_sim = 0
        self.n_eval = 0
        self.last_p: np.ndarray | None = None

    def _evaluate(self, p: np.ndarray) -> np.ndarray:
        s = self.settings
        if s.max_evaluations is not None and self.n_eval >= s.max_evaluations:
            raise _Stop(-2, f"evaluation limit ({s.max_evaluations}) reached")
        phi = self.problem.objectives(p[None, :])[0]
        self.n_eval += 1
        if s.ode_failure == "diverge" and not np.all(np.isfinite(phi)):
            raise _Stop(-1, "ODE solve failed (non-finite state) at an iterate")
        return phi

    def phi(self, p: np.ndarray) -> np.ndarray:
        k = p.tobytes()
        if k != self.key:
            self.key, self._phi = k, self._evaluate(p)
            self.last_p = p.copy()
            self.n_sim += 1
        return self._phi

    def grad(self, p: np.ndarray) -> np.ndarray:
        k = p.tobytes()
        if k != self.gkey:
            G = self.problem.gradient(p)
            if self.settings.ode_failure == "diverge" and not np.all(np.isfinite(G)):
                raise _Stop(-1, "ODE solve failed (non-finite sensitivity) at an iterate")
            self.gkey, self._grad = k, G
            self.n_sim += 6
        return self._grad

    def grad_fd(self, v: np.ndarray, to_p) -> np.ndarray:
        """dPhi/dv (2, 6) by forward differences in the solver's variables v (Matlab's rule:
        step sqrt(eps) max(|v_j|, 1) kept within [DiffMinChange, DiffMaxChange], away from the
        upper bound when the step would leave the box)."""
        k = v.tobytes()
        if k != self.gkey:
            base = self.phi(to_p(v))
            G = np.empty((base.size, 6))
            for j in range(6):
                step = float(np.clip(np.sqrt(np.finfo(float).eps) * max(abs(v[j]), 1.0), FD_MIN_STEP, FD_MAX_STEP))
                w = v.copy()
                w[j] += step
                G[:, j] = (self._evaluate(to_p(w)) - base) / step
                self.n_sim += 1
            self.gkey, self._grad = k, G
        return self._grad


def _finite_or(x: np.ndarray, big: float = 1e6) -> np.ndarray:
    return np.where(np.isfinite(x), x, big)


def _solve(problem: CVTProblem, p0: np.ndarray, objective: str, weights: np.ndarray | None,
           goals: np.ndarray, settings: SQPSettings) -> GAResult:
    """objective: "goal" (CVT eqs. 24-25) or "phi1"/"phi2" (single-objective optima giving W)."""
    st = settings
    if st.scaling == "box":
        lo, hi = problem.lower, problem.upper
        span = hi - lo
        box = [(0.0, 1.0)] * 6
    else:  # the solver sees p itself: identity map, the box as bounds
        lo, span = np.zeros(6), np.ones(6)
        box = list(zip(problem.lower.tolist(), problem.upper.tolist()))
    cache = _Cache(problem, st)
    sc = CONSTRAINT_SCALE
    to_p = lambda v: lo + v[:6] * span  # noqa: E731
    t0 = time.perf_counter()

    def dphi_dv(v):
        if st.gradients == "finite_difference":
            return cache.grad_fd(np.asarray(v[:6], float).copy(), to_p)
        return cache.grad(to_p(v)) * span[None, :]

    def g_box(v):  # -g/scale >= 0 (SLSQP convention)
        return -constraints(to_p(v)[None, :], problem.params.r_c)[0] / sc

    def g_box_jac(v):
        J = -constraint_jacobian(to_p(v)) / sc[:, None] * span[None, :]
        return np.hstack([J, np.zeros((J.shape[0], v.size - 6))])

    cons = [{"type": "ineq", "fun": g_box, "jac": g_box_jac}]
    v0 = np.clip((np.asarray(p0, float) - lo) / span, [b[0] for b in box], [b[1] for b in box])
    if not st.box_bounds:  # the start is still clipped to the box; the iterates are free
        box = [(None, None)] * 6
    stopped: _Stop | None = None
    try:
        if objective == "goal":
            w = np.asarray(weights, float)
            phi0 = _finite_or(cache.phi(to_p(v0)))
            lam0 = float(np.max((phi0 - goals) / w))
            v0 = np.append(v0, lam0)

            def goal_c(v):
                return _finite_or(-(cache.phi(to_p(v)) - w * v[6] - goals))

            def goal_jac(v):
                G = dphi_dv(v)
                return np.hstack([-_finite_or(G, 0.0), w[:, None]])

            cons.append({"type": "ineq", "fun": goal_c, "jac": goal_jac})
            fun = lambda v: v[6]  # noqa: E731
            jac = lambda v: np.r_[np.zeros(6), 1.0]  # noqa: E731
            bounds = box + [(None, None)]
        else:
            k = 0 if objective == "phi1" else 1
            s0 = max(abs(float(_finite_or(cache.phi(to_p(v0)))[k])), 1e-12)  # objective scale ~1
            fun = lambda v: float(_finite_or(cache.phi(to_p(v)))[k]) / s0  # noqa: E731
            jac = lambda v: _finite_or(dphi_dv(v)[k], 0.0) / s0  # noqa: E731
            bounds = box
        res = minimize(fun, v0, jac=jac, method="SLSQP", bounds=bounds, constraints=cons,
                       options={"maxiter": st.maxiter, "ftol": st.ftol})
        x, status, message, nit = res.x, int(res.status), str(res.message), int(res.nit)
    except _Stop as stop:  # the run ends at the last design it evaluated: no result
        stopped = stop
        last = cache.last_p if cache.last_p is not None else to_p(v0)
        x = (last - lo) / span
        status, message, nit = stop.status, stop.message, -1
    p = to_p(x)
    phi = problem.objectives(p[None, :])[0]
    cache.n_sim += 1
    g = constraints(p[None, :], problem.params.r_c)[0] / sc
    viol = float(np.max(np.maximum(g, 0.0)))
    lam = float(x[6]) if objective == "goal" and stopped is None else float("nan")
    if objective == "goal" and np.all(np.isfinite(phi)) and stopped is None:
        viol = max(viol, float(np.max(np.maximum(phi - np.asarray(weights) * lam - goals, 0.0))))
    ok = bool(stopped is None and status == 0 and np.all(np.isfinite(phi)) and viol <= st.tol_feas)
    raw = phi * problem.W if problem.normalised else phi
    return GAResult(p, raw, lam, ok, status, message, nit, cache.n_sim, viol,
                    time.perf_counter() - t0)


def goal_attainment(problem: CVTProblem, p0: np.ndarray, weights: np.ndarray,
                    goals: np.ndarray = np.ones(2), maxiter: int = 100, ftol: float = 1e-8,
                    tol_feas: float = 1e-6, settings: SQPSettings | None = None) -> GAResult:
    """CVT eqs. (24)-(25) from start p0 (6,) with scattering vector ``weights`` (2,).

    ``goals`` live in the problem's units: Phi/W (goals [1, 1]) for a ``normalised`` problem, the
    reading this project uses; raw Phi for an un-normalised one (CVT eq. 25 as printed, with the
    printed Phi^d = [1, 1]). ``settings`` (when given) replaces maxiter, ftol and tol_feas.
    """
    st = settings if settings is not None else SQPSettings(maxiter, ftol, tol_feas)
    return _solve(problem, p0, "goal", weights, np.asarray(goals, float), st)


def single_objective(problem: CVTProblem, p0: np.ndarray, which: str, maxiter: int = 100,
                     ftol: float = 1e-10, tol_feas: float = 1e-6, settings: SQPSettings | None = None) -> GAResult:
    """min Phi_which subject to g <= 0 by SLSQP (Table I's p1, p2, which give W).

    ``settings`` (when given) replaces maxiter and tol_feas; ftol stays the tighter one given
    here, since W needs the optimum itself."""
    st = SQPSettings(maxiter, ftol, tol_feas) if settings is None else \
        SQPSettings(settings.maxiter, ftol, settings.tol_feas, settings.ode_failure, settings.gradients,
                    settings.scaling, settings.max_evaluations, settings.box_bounds)
    return _solve(problem, p0, which, None, np.ones(2), st)
