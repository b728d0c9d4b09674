"""The on-line window problem of the DC-motor paper for any plant (family ``online``).

The DC paper's method (Sec. II.C-E) does not depend on the motor: at each control step the
estimated model x_bar' = f(t, x_bar, u, p_bar) is integrated over the last ``dw / dt`` samples
from the measured state at the window start, driven by the recorded inputs; with e = x - x_bar,

    J1 = integral of e^T e dt,  J2 = integral of (dJ1/dp_bar)^T (dJ1/dp_bar) dt,
    dJ1/dp_bar_i = -2 sum_j e_j s^i_j                        (DC eqs. 3-4)

where the sensitivities s^i = d x_bar / d p_bar_i follow s' = (df/dx) s + df/dp_i (the general
form of DC eqs. 7-12), zero initial conditions, integrated by the same explicit Euler map, so
they are the exact derivatives of the discretised model. The constraints are DC eqs. 15-18: the
control each candidate would produce next within [u_min, u_max], and the box.

A :class:`Plant` supplies f and its Jacobians (by hand, or derived from a sympy model by
:func:`from_sympy`), the true parameter drift and the disturbances; a :class:`Controller` the
law u = k(t, x, r, p_bar). J and G come from :func:`motorde.problems.dc_window.objectives` and
``window_constraints``, the DC motor's own. With ``engine: numba`` and the plant's and
controller's ``jit`` functions, the window is evaluated by a compiled loop built around the
user's functions (:mod:`motorde.kernels.online`).
"""
from __future__ import annotations

import inspect
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from motorde.controllers.parameter_filter import eq28_filter
from motorde.core import plugins
from motorde.core.errors import UserError
from motorde.core.problem import Evaluation
from motorde.problems.dc_window import objectives, quadrature_weights, window_constraints

# Finite-difference check of hand-written Jacobians at registration (relative step, tolerance)
FD_STEP = 1e-6
FD_RTOL = 1e-4


@dataclass(frozen=True)
class Plant:
    """A plant for the generic on-line family.

    n_x, n_p: number of states and of (estimated) parameters.
    rhs(t, x, u, p) -> (N, n_x): dx/dt for a batch, x (N, n_x), u (N,), p (N, n_p), t a float.
    jac_x(t, x, u, p) -> (N, n_x, n_x): d rhs_j / d x_k at [j, k]; jac_p(...) -> (N, n_x, n_p).
    p_true(t) -> (n+1, n_p): the true parameters at the sample times t (n+1,): their drift, and
      disturbances that enter as parameters (a load torque, say).
    p_nominal: the parameters the ``nominal`` baseline applies all run (and a start for the box).
    x0: the initial state. output: the state the reference is for (the tracking error's).
    disturbance(t) -> (n+1, n_x): optional, added to the true plant's dx/dt only (the estimated
      model never sees it).
    jit: optional (rhs, jac_x, jac_p) numba functions of one candidate writing into ``out``:
      rhs(t, x, u, p, out (n_x,)), jac_x(t, x, u, p, out (n_x, n_x)), jac_p(t, x, u, p, out (n_x, n_p)),
      for ``optimiser.engine: numba`` (docs/plugins.md, "The fast path").
    """

    n_x: int
    n_p: int
    rhs: Callable
    jac_x: Callable
    jac_p: Callable
    p_true: Callable
    p_nominal: tuple
    x0: tuple
    output: int = 0
    disturbance: Callable | None = None
    state_names: tuple = ()
    param_names: tuple = ()
    jit: tuple | None = None


@dataclass(frozen=True)
class Controller:
    """A control law for the generic on-line family.

    law(t, x, r, P, gains) -> u (N,): the control each parameter vector of P (N, n_p) gives in the
    measured state x (n_x,) for the reference value r; gains: the config's ``controller.gains``
    ({name: float}, defaults from ``gains`` here).
    jit: optional numba law(t, x, r, p, g) -> float of one candidate, g the gains as an array in the
    order of ``gains`` (docs/plugins.md, "The fast path").
    """

    law: Callable
    gains: dict = field(default_factory=dict)
    jit: Callable | None = None


PLANTS: plugins.Registry = plugins.Registry("plant")
CONTROLLERS: plugins.Registry = plugins.Registry("controller")


def _shape_problem(name: str, what: str, value, shape: tuple) -> str | None:
    a = np.asarray(value)
    if a.shape != shape:
        return f"{what} gives shape {a.shape}, expected {shape}"
    if not np.isfinite(a).all():
        return f"{what} is not finite at the nominal point"
    return None


def check_plant(plant: Plant) -> list[str]:
    """What is wrong with ``plant`` (empty when nothing): the shapes of every function on a batch
    of two at the nominal point, and the Jacobians against central finite differences there."""
    nx, npar = plant.n_x, plant.n_p
    out = []
    if len(plant.x0) != nx or len(plant.p_nominal) != npar:
        return [f"x0 has {len(plant.x0)} values and p_nominal {len(plant.p_nominal)}; expected {nx} and {npar}"]
    if not 0 <= plant.output < nx:
        return [f"output {plant.output} is not a state index below n_x = {nx}"]
    x = np.tile(np.asarray(plant.x0, float), (2, 1)) + np.array([[0.1], [0.2]])
    p = np.tile(np.asarray(plant.p_nominal, float), (2, 1))
    u = np.array([0.5, 1.0])
    try:
        f0 = plant.rhs(0.0, x, u, p)
        checks = [("rhs", f0, (2, nx)), ("jac_x", plant.jac_x(0.0, x, u, p), (2, nx, nx)),
                  ("jac_p", plant.jac_p(0.0, x, u, p), (2, nx, npar)),
                  ("p_true", plant.p_true(np.array([0.0, 0.1, 0.2])), (3, npar))]
        if plant.disturbance is not None:
            checks.append(("disturbance", plant.disturbance(np.array([0.0, 0.1, 0.2])), (3, nx)))
    except Exception as exc:  # noqa: BLE001 - the user's function: say which failed, in one line
        return [f"a plant function raised {type(exc).__name__}: {str(exc).splitlines()[0] if str(exc) else ''}"]
    out += [m for what, v, shape in checks if (m := _shape_problem("", what, v, shape))]
    if out:
        return out
    for what, var, jac in (("jac_x", "x", plant.jac_x), ("jac_p", "p", plant.jac_p)):
        base = x if var == "x" else p
        J = np.asarray(jac(0.0, x, u, p), float)
        for k in range(base.shape[1]):
            h = FD_STEP * max(1.0, float(np.abs(base[:, k]).max()))
            hi, lo = base.copy(), base.copy()
            hi[:, k] += h
            lo[:, k] -= h
            args_hi = (hi, p) if var == "x" else (x, hi)
            args_lo = (lo, p) if var == "x" else (x, lo)
            fd = (np.asarray(plant.rhs(0.0, args_hi[0], u, args_hi[1])) -
                  np.asarray(plant.rhs(0.0, args_lo[0], u, args_lo[1]))) / (2 * h)
            scale = max(1.0, float(np.abs(fd).max()), float(np.abs(J[:, :, k]).max()))
            if not np.allclose(J[:, :, k], fd, rtol=FD_RTOL, atol=FD_RTOL * scale):
                return [f"{what}[:, {k}] does not match the finite differences of rhs (max difference "
                        f"{float(np.abs(J[:, :, k] - fd).max()):.3g} at the nominal point)"]
    return out


def register_plant(name: str, plant: Plant) -> None:
    """Add plant ``name`` for ``family: online``; UserError naming what fails :func:`check_plant`."""
    if not isinstance(plant, Plant):
        raise UserError(f"plant {name!r}: {type(plant).__name__} is not a motorde Plant")
    bad = check_plant(plant)
    if bad:
        raise UserError(f"plant {name!r}: " + "; ".join(bad) + " (docs/plugins.md, 'A plant')")
    PLANTS.register(name, plant)


def register_controller(name: str, law: Callable | Controller, *, gains: dict | None = None,
                        jit: Callable | None = None) -> None:
    """Add controller ``name`` for ``family: online``: a :class:`Controller`, or its law (with
    ``gains`` {name: default} and the optional ``jit`` law)."""
    ctl = law if isinstance(law, Controller) else Controller(law, dict(gains or {}), jit)
    if not callable(ctl.law):
        raise UserError(f"controller {name!r}: the law is not callable")
    n_args = len(inspect.signature(ctl.law).parameters)
    if n_args != 5:
        raise UserError(f"controller {name!r}: law takes {n_args} arguments; expected law(t, x, r, P, gains)")
    CONTROLLERS.register(name, ctl)


def lookup(registry: plugins.Registry, name: str):
    if name not in registry:
        plugins.load_entry_points()  # a worker: the installed plugins come on first use
    return registry[name]


# --- the window problem ---------------------------------------------------------------------------

def simulate(plant: Plant, P: np.ndarray, t0: float, x_start: np.ndarray, u: np.ndarray,
             dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Euler-integrate the estimated model and its sensitivities for every row of P (N, n_p).

    Returns xb (N, n+1, n_x) and S (N, n+1, n_p, n_x), S[:, k, i, j] = d xb_j / d p_i (the layout
    of :func:`motorde.problems.dc_window.simulate_window`)."""
    N, n = P.shape[0], u.shape[0]
    xb = np.empty((N, n + 1, plant.n_x))
    S = np.zeros((N, n + 1, plant.n_p, plant.n_x))
    xb[:, 0] = x_start
    with np.errstate(all="ignore"):  # the user's functions: a bad candidate is infeasible, not an error
        for k in range(n):  # the window's samples; the population stays vectorised
            t = t0 + k * dt
            x, s = xb[:, k], S[:, k]
            uk = np.full(N, u[k])
            xb[:, k + 1] = x + dt * plant.rhs(t, x, uk, P)
            A = plant.jac_x(t, x, uk, P)                       # (N, n_x, n_x)
            B = plant.jac_p(t, x, uk, P)                       # (N, n_x, n_p)
            # s^i' = A s^i + B[:, :, i]; S holds s^i as rows: S' = S A^T + B^T, summed over the
            # states m in order. An entry of A that is exactly 0 adds nothing, also against an
            # infinite s (0 * inf would be NaN): the sums are then those of a model written out
            # term by term, such as the DC motor's (dc_window.simulate_window), to the bit.
            AS = np.zeros_like(s)
            for m in range(plant.n_x):
                a = A[:, None, :, m]                           # (N, 1, n_x): d f_j / d x_m
                AS += np.where(a != 0.0, a * s[:, :, m:m + 1], 0.0)
            S[:, k + 1] = s + dt * (AS + B.transpose(0, 2, 1))
    return xb, S


@dataclass
class ControlSetting:
    """What g1/g2 need: the measured state x (n_x,) the next control uses, its time and reference,
    the filter state the candidate would be blended with (None: unfiltered), and the gains."""

    t: float
    x: np.ndarray
    r: float
    p_prev: np.ndarray | None
    alpha: float
    gains: dict


class OnlineWindowProblem:
    """One window as a constrained two-objective problem over p_bar (D = n_p), for any plant.

    Constraint columns [g1, g2, g3 (D), g4 (D)] in groups 0..3, as the DC motor's."""

    n_obj = 2

    def __init__(self, plant: Plant, controller: Controller, t0: float, x_start: np.ndarray, u: np.ndarray,
                 x_meas: np.ndarray, dt: float, ctl: ControlSetting, lower: np.ndarray, upper: np.ndarray,
                 u_min: float, u_max: float, quadrature: str = "rectangle", compiled=None):
        self.plant, self.controller = plant, controller
        self.t0, self.x_start, self.u, self.x_meas, self.dt = t0, x_start, u, x_meas, dt
        self.ctl = ctl
        self.n_var = plant.n_p
        self.lower, self.upper = np.asarray(lower, float), np.asarray(upper, float)
        self.u_min, self.u_max = float(u_min), float(u_max)
        self.weights = quadrature_weights(u.shape[0], dt, quadrature)
        self.constraint_groups = np.array([0, 1] + [2] * plant.n_p + [3] * plant.n_p)
        span = self.upper - self.lower
        self.constraint_scale = np.concatenate([[u_max - u_min] * 2, span, span])
        self.compiled = compiled  # kernels.online evaluator for this plant and controller, or None
        self.n_evaluations = 0

    def control(self, X: np.ndarray) -> np.ndarray:
        """u (N,) each candidate would apply next (after the DC eq. 28 filter when it runs)."""
        c = self.ctl
        Pa = X if c.p_prev is None else eq28_filter(X, c.p_prev, c.alpha)
        with np.errstate(all="ignore"):  # the user's functions: a bad candidate is infeasible, not an error
            return np.asarray(self.controller.law(c.t, c.x, c.r, Pa, c.gains), float).reshape(X.shape[0])

    def evaluate(self, X: np.ndarray) -> Evaluation:
        self.n_evaluations += X.shape[0]
        if self.compiled is not None:
            return self.compiled(self, X)
        xb, S = simulate(self.plant, X, self.t0, self.x_start, self.u, self.dt)
        J, _ = objectives(xb, S, np.concatenate([self.x_start[None], self.x_meas]), self.weights)
        u_next = self.control(X)
        return Evaluation(J, window_constraints(X, u_next, u_next, self.lower, self.upper, self.u_min, self.u_max))


# --- a plant from a symbolic model ----------------------------------------------------------------

def from_sympy(states: Sequence, params: Sequence, u: Any, f: Sequence, *, p_true: Callable,
               p_nominal: Sequence[float], x0: Sequence[float], output: int = 0, t: Any = None,
               disturbance: Callable | None = None, jit: bool = True) -> Plant:
    """A :class:`Plant` from a sympy model dx/dt = f(t, x, u, p): ``states``, ``params`` lists of
    sympy symbols, ``u`` (and optionally ``t``) symbols, ``f`` the list of n_x expressions. The
    Jacobians are derived by sympy; the numpy functions are vectorised by ``lambdify``, and with
    ``jit`` (numba installed) the compiled functions of the fast path are generated too.

    sin, cos and atan2 in the expressions are the C library's (``kernels.libm``), so a plant built
    of them gives the same floats on every CPU; numpy's other transcendental loops (exp, tanh, ...)
    are chosen by CPU when numpy is imported (docs/plugins.md, "Same numbers on another CPU")."""
    import sympy as sp

    tsym = t if t is not None else sp.Symbol("t")
    f = sp.Matrix(list(f))
    X, Pm = sp.Matrix(list(states)), sp.Matrix(list(params))
    jx, jp = f.jacobian(X), f.jacobian(Pm)
    nx, npar = len(states), len(params)
    args = [tsym, *states, u, *params]

    def vectorised(exprs, shape):
        from motorde.kernels import libm

        # each libm ufunc looked up when the expression is first evaluated: building one starts
        # numba (~1 s of CPU), which a process that only validates, lists or reports does not need
        fn = sp.lambdify(args, list(exprs), modules=[{"sin": lambda v: libm.sin(v), "cos": lambda v: libm.cos(v),
                                                      "atan2": lambda y, x: libm.arctan2(y, x)}, "numpy"])

        width = int(np.prod(shape))

        def call(t, x, uu, p):
            # column by column (x (N, n_x), p (N, n_p)); a constant entry broadcasts into its column
            vals = fn(t, *x.T, uu, *p.T)
            out = np.empty((x.shape[0], width))
            for j, v in enumerate(vals):
                out[:, j] = v
            return out.reshape((x.shape[0], *shape))
        return call

    kernels = _sympy_jit(args, states, params, u, tsym, f, jx, jp) if jit else None
    return Plant(nx, npar, vectorised(f, (nx,)), vectorised(jx, (nx, nx)), vectorised(jp, (nx, npar)),
                 p_true, tuple(float(v) for v in p_nominal), tuple(float(v) for v in x0), output, disturbance,
                 tuple(map(str, states)), tuple(map(str, params)), kernels)


def _sympy_jit(args, states, params, u, tsym, f, jx, jp):
    """(rhs, jac_x, jac_p) numba functions of one candidate writing into ``out``, generated from
    the expressions (None when numba is missing)."""
    try:
        from numba import njit
    except ImportError:  # pragma: no cover - numba is a dependency
        return None
    import sympy as sp
    from sympy.printing.pycode import PythonCodePrinter

    names = {s: sp.Symbol(f"x[{i}]") for i, s in enumerate(states)}
    names.update({s: sp.Symbol(f"p[{i}]") for i, s in enumerate(params)})
    names.update({u: sp.Symbol("u"), tsym: sp.Symbol("t")})
    printer = PythonCodePrinter({"fully_qualified_modules": True})

    def source(fname, entries):
        lines = [f"def {fname}(t, x, u, p, out):"]
        lines += [f"    out[{idx}] = {printer.doprint(expr.xreplace(names))}" for idx, expr in entries]
        return "\n".join(lines)

    import math

    made = []
    for fname, M in (("rhs", f), ("jac_x", jx), ("jac_p", jp)):
        if M.shape[1] == 1:
            entries = [(str(i), M[i, 0]) for i in range(M.shape[0])]
        else:
            entries = [(f"{i}, {j}", M[i, j]) for i in range(M.shape[0]) for j in range(M.shape[1])]
        ns = {"math": math}
        exec(source(fname, entries), ns)  # noqa: S102 - code printed from the user's own expressions
        made.append(njit(cache=False, error_model="numpy")(ns[fname]))
    return tuple(made)


# --- the DC motor as an instance --------------------------------------------------------------------
#
# The paper's motor as a plant and controller of this family: the same functions as the DC-motor
# family's numpy reference (plants.dc_motor.rhs, controllers.inverse_dynamics), so that a run of
# ``family: online`` with ``plant.name: dc_motor`` and ``controller.name: dc_inverse_dynamics``
# gives the DC-motor family's numpy run to the bit, for the paper's default readings
# (tests/families/online/test_loop.py).

def _dc_jac_x(t, x, u, p):
    """d f / d x of DC eq. 1 (N, 3, 3): the coefficients of DC eqs. 7-12's s terms."""
    J = np.zeros((x.shape[0], 3, 3))
    J[:, 0, 1] = 1.0
    J[:, 1, 1], J[:, 1, 2] = -p[:, 0], p[:, 1]
    J[:, 2, 1], J[:, 2, 2] = -p[:, 2], -p[:, 3]
    return J


def _dc_jac_p(t, x, u, p):
    """d f / d p of DC eq. 1 (N, 3, 6): the forcing terms of DC eqs. 7-12."""
    J = np.zeros((x.shape[0], 3, 6))
    J[:, 1, 0], J[:, 1, 1], J[:, 1, 5] = -x[:, 1], x[:, 2], -1.0
    J[:, 2, 2], J[:, 2, 3], J[:, 2, 4] = -x[:, 1], -x[:, 2], u
    return J


def dc_motor_plant(drift: float | None = None, load: float | None = None,
                   load_window: tuple[float, float] = (1.0, 2.0)) -> Plant:
    """The DC motor (DC eq. 1, x = [q, dq, i], p = p1..p6) with the true drift and load of Table 1
    (defaults: the paper's), the nominal p of Table 1 and x(0) = 0; the output is the speed x2."""
    from motorde.plants import dc_motor as dc

    drift = dc.DRIFT if drift is None else drift
    load = dc.TAU_LOAD if load is None else load
    return Plant(3, 6, dc.rhs, _dc_jac_x, _dc_jac_p,
                 lambda t: dc.true_parameters(t, drift, load, tuple(load_window)),
                 tuple(float(v) for v in dc.nominal_parameters()), (0.0, 0.0, 0.0), output=1,
                 state_names=("q", "dq", "i"), param_names=("p1", "p2", "p3", "p4", "p5", "p6"))


def dc_inverse_dynamics(t, x, r, P, gains):
    """DC eq. 2 with the model's acceleration estimate (reading note 2's default) and reference r = w_r;
    gains kp, kd and p1p6_sign (-1: derived from DC eq. 1, +1: as printed)."""
    from motorde.controllers.inverse_dynamics import ACCELERATION_ESTIMATES, acceleration_estimate, control

    acc = acceleration_estimate(ACCELERATION_ESTIMATES.model, x, P, x2_prev=np.nan, dt=np.nan, p_true=None)
    return control(x, P, acc, kp=gains["kp"], kd=gains["kd"], w_ref=r, p1p6_sign=gains["p1p6_sign"])


def _register_dc_motor() -> None:
    from motorde.controllers.inverse_dynamics import KD, KP, P1P6_SIGNS

    PLANTS.register("dc_motor", dc_motor_plant(), builtin=True)
    CONTROLLERS.register("dc_inverse_dynamics",
                         Controller(dc_inverse_dynamics, {"kp": KP, "kd": KD, "p1p6_sign": P1P6_SIGNS["derived"]}),
                         builtin=True)


_register_dc_motor()
