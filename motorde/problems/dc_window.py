"""The on-line window problem of the DC-motor paper (Section II.C-E).

At each control step the controller parameters p_bar are re-estimated on the last
``n = dw / dt`` samples: the estimated model (DC eq. 1 with p_bar, "estimated dynamics",
Definition 2) starts from the *measured* state at the window start and is driven by the
*recorded* inputs, both integrated by explicit Euler like the plant (Algorithm 1 line 13).

Objectives (DC eq. 3), with e_bar = x - x_bar (3 states):
    J1 = integral of e_bar^T e_bar dt                         (modelled error)
    J2 = integral of (dJ1/dp_bar)^T (dJ1/dp_bar) dt            (its sensitivity)
    dJ1/dp_bar_i = -2 sum_j e_bar_j s^i_j                      (DC eq. 4, instantaneous)
The state sensitivities s^i_j = d x_bar_j / d p_bar_i follow DC eqs. 7-12, zero initial
conditions, integrated by the same Euler map, so they are the exact derivatives of the
discretised model.

Constraints (DC eqs. 15-18): g1 = u - u_max, g2 = u_min - u for the control the candidate
would produce at the next step, g3 = p_bar - p_max, g4 = p_min - p_bar.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from motorde.controllers.inverse_dynamics import ACCELERATION_ESTIMATES, acceleration_estimate, control
from motorde.controllers.parameter_filter import eq28_filter
from motorde.core.choices import choices
from motorde.core.problem import VIOLATION_MEASURES, Evaluation

# window.quadrature (reading note 9)
QUADRATURES = choices("Quadratures", "rectangle trapezoid")
# optimiser.engine: how the closed loop runs and DCWindowProblem.evaluate computes J and G, the
# compiled kernels or the numpy reference
ENGINES = choices("Engines", "numba numpy")
N_STATE = 3
N_PARAM = 6


@dataclass
class WindowData:
    """Recorded data of one window.

    x_start: (3,) measured state at the window start t_m = t_n - dw.
    u: (n,) inputs applied on each of the n steps.
    x_meas: (n, 3) measured states at the end of each step (t_m + dt ... t_n).
    """

    x_start: np.ndarray
    u: np.ndarray
    x_meas: np.ndarray
    dt: float


@dataclass
class ControlContext:
    """What g1/g2 need to predict the control a candidate would produce.

    x: (3,) state the next control is computed from; x2_prev: previous measured speed
    (for the backward-difference acceleration); p_true: (6,) true p (only for the "plant"
    acceleration); p_prev: (6,) previous value the filter blends with (None: no filter).
    """

    x: np.ndarray
    x2_prev: float
    p_true: np.ndarray
    p_prev: np.ndarray | None
    alpha: float
    kp: float
    kd: float
    w_ref: float
    p1p6_sign: float
    acceleration: str
    dt: float
    # Reading "g1/g2 hold for every t_n in Omega" (DC eqs. 15-16): the window's own samples at
    # which the candidate's control is also checked; None checks the next control only.
    x_window: np.ndarray | None = None        # (m, 3) measured states
    x2_prev_window: np.ndarray | None = None  # (m,) the speed one sample before each
    p_true_window: np.ndarray | None = None   # (m, 6) true p (for the "plant" acceleration)


def simulate_window(P: np.ndarray, w: WindowData) -> tuple[np.ndarray, np.ndarray]:
    """Euler-integrate the estimated model and its sensitivities for every row of ``P``.

    P: (N, 6). Returns x_bar (N, n+1, 3) and S (N, n+1, 6, 3) with S[:, k, i, j] = s^i_j.
    """
    N, n = P.shape[0], w.u.shape[0]
    xb = np.empty((N, n + 1, 3))
    S = np.zeros((N, n + 1, 6, 3))
    xb[:, 0] = w.x_start
    p1, p2, p3, p4, p5, p6 = (P[:, k] for k in range(6))
    dt = w.dt
    with np.errstate(over="ignore", invalid="ignore"):
        for k in range(n):  # n = 10 steps; the population stays vectorised
            x = xb[:, k]
            s = S[:, k]
            u = w.u[k]
            xb[:, k + 1, 0] = x[:, 0] + dt * x[:, 1]
            xb[:, k + 1, 1] = x[:, 1] + dt * (-p1 * x[:, 1] + p2 * x[:, 2] - p6)
            xb[:, k + 1, 2] = x[:, 2] + dt * (-p3 * x[:, 1] - p4 * x[:, 2] + p5 * u)
            ds = np.empty_like(s)
            ds[:, :, 0] = s[:, :, 1]
            ds[:, :, 1] = -p1[:, None] * s[:, :, 1] + p2[:, None] * s[:, :, 2]
            ds[:, :, 2] = -p3[:, None] * s[:, :, 1] - p4[:, None] * s[:, :, 2]
            ds[:, 0, 1] -= x[:, 1]   # DC eq. 7:  d f2 / d p1 = -x2
            ds[:, 1, 1] += x[:, 2]   # DC eq. 8:  d f2 / d p2 = +x3
            ds[:, 2, 2] -= x[:, 1]   # DC eq. 9:  d f3 / d p3 = -x2
            ds[:, 3, 2] -= x[:, 2]   # DC eq. 10: d f3 / d p4 = -x3
            ds[:, 4, 2] += u         # DC eq. 11: d f3 / d p5 = +u
            ds[:, 5, 1] -= 1.0       # DC eq. 12: d f2 / d p6 = -1
            S[:, k + 1] = s + dt * ds
    return xb, S


def quadrature_weights(n: int, dt: float, rule: str) -> np.ndarray:
    """Weights (n+1,) over the samples t_m..t_n. e_bar(t_m) = 0 by construction."""
    w = np.full(n + 1, dt)
    if rule == QUADRATURES.rectangle:  # right-endpoint rule: every measured sample counts once
        w[0] = 0.0
    elif rule == QUADRATURES.trapezoid:
        w[0] = w[-1] = 0.5 * dt
    else:
        raise ValueError(f"quadrature {rule!r}: allowed {', '.join(QUADRATURES)}")
    return w


def window_objectives(P: np.ndarray, w: WindowData, rule: str = "rectangle") -> tuple[np.ndarray, np.ndarray]:
    """J = [J1, J2] (N, 2) and the discrete gradient dJ1/dp_bar (N, 6).

    The gradient is the exact derivative of the discretised J1, which is what the
    finite-difference test checks.
    """
    xb, S = simulate_window(P, w)
    weights = quadrature_weights(w.u.shape[0], w.dt, rule)
    return objectives(xb, S, np.concatenate([w.x_start[None], w.x_meas]), weights)


def objectives(xb: np.ndarray, S: np.ndarray, x_all: np.ndarray, weights: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """J = [J1, J2] (N, 2) and dJ1/dp_bar (N, D) of DC eqs. 3-4 for any model: xb (N, n+1, n_x) the
    estimated states, S (N, n+1, D, n_x) their sensitivities (S[:, k, i, j] = d xb_j / d p_i),
    x_all (n+1, n_x) the measured states, weights (n+1,) the quadrature."""
    with np.errstate(over="ignore", invalid="ignore"):
        e = x_all[None] - xb                             # (N, n+1, n_x)
        inst_grad = -2.0 * np.einsum("nkij,nkj->nki", S, e)  # (N, n+1, D), DC eq. 4
        J1 = np.einsum("k,nk->n", weights, (e * e).sum(axis=2))
        J2 = np.einsum("k,nk->n", weights, (inst_grad * inst_grad).sum(axis=2))
        dJ1 = np.einsum("k,nki->ni", weights, inst_grad)
    return np.stack([J1, J2], axis=1), dJ1


def window_constraints(X: np.ndarray, u_lo: np.ndarray, u_hi: np.ndarray, lower: np.ndarray, upper: np.ndarray,
                       u_min: float, u_max: float) -> np.ndarray:
    """G = [g1, g2, g3 (D), g4 (D)] (N, 2 + 2 D) of DC eqs. 15-18, from each candidate's smallest and
    largest control u_lo, u_hi (N,); g <= 0 is satisfied, a non-finite u is a violation."""
    with np.errstate(invalid="ignore"):
        return np.concatenate([(u_hi - u_max)[:, None], (u_min - u_lo)[:, None], X - upper, lower - X], axis=1)


def _as_applied(P: np.ndarray, c: ControlContext) -> np.ndarray:
    """Candidates P (N, 6) as the controller would apply them: after the DC eq. 28 filter
    (``c.p_prev`` None: unfiltered)."""
    return P if c.p_prev is None else eq28_filter(P, c.p_prev, c.alpha)


def predicted_control(P: np.ndarray, c: ControlContext) -> np.ndarray:
    """u (N,) that each candidate would apply at the next step, DC eq. 2."""
    Pa = _as_applied(P, c)
    acc = acceleration_estimate(c.acceleration, c.x, Pa, x2_prev=c.x2_prev, dt=c.dt, p_true=c.p_true)
    return control(c.x, Pa, acc, kp=c.kp, kd=c.kd, w_ref=c.w_ref, p1p6_sign=c.p1p6_sign)


def control_range(P: np.ndarray, c: ControlContext) -> tuple[np.ndarray, np.ndarray]:
    """Smallest and largest u (N,) each candidate would produce: at the next step, and also at
    every sample of ``c.x_window`` when given. Non-finite u propagates (it is infeasible)."""
    u_next = predicted_control(P, c)
    if c.x_window is None:
        return u_next, u_next
    Pa = _as_applied(P, c)
    lo, hi = u_next.copy(), u_next.copy()
    for j in range(c.x_window.shape[0]):  # m = dw / dt samples; the population stays vectorised
        xj = c.x_window[j]
        acc = acceleration_estimate(c.acceleration, xj, Pa, x2_prev=c.x2_prev_window[j], dt=c.dt,
                                    p_true=c.p_true_window[j])
        uj = control(xj, Pa, acc, kp=c.kp, kd=c.kd, w_ref=c.w_ref, p1p6_sign=c.p1p6_sign)
        lo = np.where(np.isfinite(uj), np.minimum(lo, uj), np.nan)
        hi = np.where(np.isfinite(uj), np.maximum(hi, uj), np.nan)
    return lo, hi


class DCWindowProblem:
    """One window as a constrained two-objective problem over p_bar (D = 6).

    Constraint columns: [g1, g2, g3 (6), g4 (6)] in groups 0, 1, 2, 3 (Algorithm 2 sums
    k = 1..4, i.e. counts g3 and g4 as one constraint each).
    """

    n_var = N_PARAM
    n_obj = 2

    def __init__(self, window: WindowData, ctx: ControlContext, lower: np.ndarray, upper: np.ndarray,
                 u_min: float, u_max: float, quadrature: str = "rectangle", engine: str = "numpy"):
        if engine not in ENGINES:
            raise ValueError(f"engine {engine!r}: allowed {', '.join(ENGINES)}")
        self.window, self.ctx = window, ctx
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        self.u_min, self.u_max = float(u_min), float(u_max)
        self.quadrature = quadrature
        self.engine = engine
        self.constraint_groups = np.array([0, 1] + [2] * 6 + [3] * 6)
        span = self.upper - self.lower
        self.constraint_scale = np.concatenate([[u_max - u_min] * 2, span, span])
        self.n_evaluations = 0
        self._kernel_args: tuple | None = None  # built on the first numba evaluation

    def _numba_args(self) -> tuple:
        """The window and control-context arguments of ``dc.window.evaluate_window``.

        Built once per problem (a window is evaluated 1 + G_max times): contiguous float
        arrays and option codes in the kernel's order. (0, .) arrays stand for "no window
        samples", which the kernel ignores when ``u_over_window`` is False.
        """
        if self._kernel_args is None:
            w, c = self.window, self.ctx
            f64 = lambda a: np.ascontiguousarray(a, dtype=float)  # noqa: E731
            over = c.x_window is not None
            self._kernel_args = (
                f64(w.x_start), f64(w.u), f64(w.x_meas), quadrature_weights(w.u.shape[0], w.dt, self.quadrature),
                float(w.dt), f64(c.x), float(c.x2_prev), f64(c.p_true),
                f64(c.p_prev) if c.p_prev is not None else np.zeros(N_PARAM), c.p_prev is not None,
                float(c.alpha), float(c.kp), float(c.kd), float(c.w_ref), float(c.p1p6_sign),
                ACCELERATION_ESTIMATES.index(c.acceleration), self.lower, self.upper, self.u_min, self.u_max,
                # any measure: the kernel's violation is discarded, see _evaluate_numba
                VIOLATION_MEASURES.index("magnitude"),
                f64(self.constraint_scale), over,
                f64(c.x_window) if over else np.empty((0, N_STATE)),
                f64(c.x2_prev_window) if over else np.empty(0),
                f64(c.p_true_window) if over else np.empty((0, N_PARAM)))
        return self._kernel_args

    def _evaluate_numba(self, X: np.ndarray) -> Evaluation:
        """J and G from the compiled ``evaluate_window`` (tested against the numpy path to rtol
        1e-12 on J, bit for bit on G). Its violation/feasibility outputs are dropped so that
        ``core.problem.violation`` stays the single definition every optimiser sees."""
        from motorde.kernels.dc import N_CON, evaluate_window

        P = np.ascontiguousarray(X, dtype=float)
        n = P.shape[0]
        J, G = np.empty((n, 2)), np.empty((n, N_CON))
        a = self._numba_args()
        evaluate_window(P, n, *a, J, G, np.empty(n), np.empty(n, np.bool_))
        return Evaluation(J, G)

    def evaluate(self, X: np.ndarray) -> Evaluation:
        if self.engine == ENGINES.numba:
            self.n_evaluations += X.shape[0]
            return self._evaluate_numba(X)
        J, _ = window_objectives(X, self.window, self.quadrature)
        u_lo, u_hi = control_range(X, self.ctx)
        G = window_constraints(X, u_lo, u_hi, self.lower, self.upper, self.u_min, self.u_max)
        self.n_evaluations += X.shape[0]
        return Evaluation(J, G)
