"""Pinion-rack CVT with PI offset control: CVT eqs. (16)-(22) of Portilla-Flores et al. (2007).

State (paper's x, plus the PI integral and the two objective integrands):
  x1 = theta_dot (rotor speed, rad/s), x2 = i (motor current, A), x3 = e (offset, m),
  x4 = e_dot (m/s), z = int_0^t (x_ref - x1) dt, I1 = int L1 dt, I2 = int u^2 dt.

Design p = [N, m, h, e_max, Kp, KI] = [p1..p6] (CVT eq. 14), r = p1 p2 / 2 (CVT eq. 13).

Numerical scheme (docs/reproduction-cvt.md, "integrator"): the offset drive (x2, x4, x3) is
*linear with constant coefficients* (none of R, L, n Kb/d, M + J_eq/d^2 depends on p) and
stiff: its eigenvalues are ~ -600 +- 8000j rad/s.  It is propagated exactly with the matrix
exponential of its 3x3 system, the forcing w = [u, cos theta_R] being taken linear over the
step (first-order-hold exponential integrator).  The slow rotor speed x1 and the PI integral z
use Heun's predictor-corrector.  The whole step is second order and unconditionally stable
in the stiff mode, so h = 1 ms is enough for 0.1 % on Phi1 and Phi2 (tests/plants/test_cvt.py).

The kernel is written type-generically so that numba compiles a complex128 version too:
running it with p + i eps e_j gives the forward sensitivities of CVT eqs. (28)-(29)
(complex-step: f_x s + f_p evaluated exactly); theta_R's wrap uses the real part only, which
is precisely the "plain" sensitivity equation that ignores the jump terms (reading note 5).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import NamedTuple

import numpy as np
from scipy.linalg import expm

from motorde.kernels import cvt as C

N_VAR = 6


@dataclass(frozen=True)
class CVTParams:
    """System constants of Sec. 3.1 plus the calibrated unknowns (reading note 1).

    Angles in degrees (reading note 2). ``rho``, ``r_c``, ``r_s``, ``J_eq``, ``mu`` and
    ``phi2_half`` are not given by the paper: their values come from the calibration
    (configs/cvt_*.yaml, docs/reproduction-cvt.md).
    """

    b1: float = 1.1
    b2: float = 0.05
    T_m: float = 8.789
    T_L: float = 0.0
    lambda_s_deg: float = 5.4271
    phi_deg: float = 20.0
    M: float = 10.0
    r_p: float = 4.188e-3
    K_f: float = 63.92e-3
    K_b: float = 63.92e-3
    R_m: float = 10.0
    L: float = 0.01061
    b_l: float = 0.015
    b_c: float = 0.025
    n: float = (22 * 40 * 33) / (9 * 8 * 9)
    x0: tuple[float, float, float, float] = (7.5, 0.0, 0.0, 0.0)
    x_ref: float = 3.2
    t_final: float = 10.0
    # --- unknowns (calibrated) ---
    rho: float = 7850.0
    r_c: float = 0.25
    r_s: float = 0.02
    J_eq: float = 1.0e-5
    mu: float = 0.0            # CVT eq. (8) friction; 0 gives eta = 1, i.e. CVT eq. (16) literally
    phi2_half: bool = False    # True: Phi2 = 1/2 int u^2 (CVT eq. 11); False: int u^2 (CVT eq. 15)
    # reading note 3: "design" uses r = p1 p2 / 2 in A and CVT eq. (16) as printed; "fixed" uses
    # the listed r = 0.0254 m there (Phi1's integrand keeps p1 p2 as CVT eq. 15 prints it)
    r_dynamics: str = "design"
    r_fixed: float = 0.0254
    # --- numerics ---
    dt: float = 1.0e-3
    # which compiled integrator ``simulate`` runs by default (``KERNELS``): "auto" is the
    # production choice; "sequential" is the one-design kernel, the population kernel's reference
    kernel: str = "auto"

    @property
    def d(self) -> float:
        """Lead-screw function d = r_p tan(lambda_s), CVT eq. (21)."""
        return self.r_p * math.tan(math.radians(self.lambda_s_deg))

    def with_(self, **kw) -> "CVTParams":
        return replace(self, **kw)


# indices of the constant vector passed to the kernel
_C_NAMES = ("b1", "b2", "T_m", "T_L", "x_ref", "rho", "r_c", "r_s", "mu", "q2", "r_fixed")


def _consts(P: CVTParams) -> np.ndarray:
    q2 = 0.5 if P.phi2_half else 1.0
    r_fixed = P.r_fixed if P.r_dynamics == "fixed" else 0.0
    return np.array([P.b1, P.b2, P.T_m, P.T_L, P.x_ref, P.rho, P.r_c, P.r_s, P.mu, q2, r_fixed],
                    dtype=np.float64)


def fast_matrices(P: CVTParams) -> tuple[np.ndarray, np.ndarray]:
    """F (3, 3) and B (3, 2) of the offset drive y = [x2, x4, x3]: y' = F y + B [u, cos theta_R]."""
    d = P.d
    kb, kf = P.n * P.K_b / d, P.n * P.K_f / d
    c = P.b_l + P.b_c / (P.r_p * d)
    m = P.M + P.J_eq / d**2
    Q = (P.T_m / P.r_p) * math.tan(math.radians(P.phi_deg))
    F = np.array([[-P.R_m / P.L, -kb / P.L, 0.0],
                  [kf / m, -c / m, 0.0],
                  [0.0, 1.0, 0.0]])
    B = np.array([[1.0 / P.L, 0.0],
                  [0.0, -Q / m],
                  [0.0, 0.0]])
    return F, B


@lru_cache(maxsize=64)
def propagators(P: CVTParams, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """E = exp(hF) (3,3); G1, G2 (3,2): y(h) = E y0 + G1 w0 + G2 (w1 - w0)/h (first-order hold)."""
    F, B = fast_matrices(P)
    Z = np.zeros((7, 7))
    Z[:3, :3] = F
    Z[:3, 3:5] = B
    Z[3:5, 5:7] = np.eye(2)
    X = expm(Z * h)
    # cached: one expm per (model, step) instead of one per simulate call; callers must not
    # modify the arrays (the kernels only read them)
    return X[:3, :3].copy(), X[:3, 3:5].copy(), X[:3, 5:7].copy()


def n_steps(P: CVTParams) -> int:
    return int(round(P.t_final / P.dt))


KERNELS = ("auto", "population", "sequential")


def simulate(X: np.ndarray, P: CVTParams, kernel: str | None = None) -> np.ndarray:
    """Un-normalised objectives [Phi1, Phi2] (N, 2) of designs X (N, 6) (float or complex).

    kernel (default ``P.kernel``): "population" (float X only: all designs in lockstep, SIMD,
    ``kernels.cvt.simulate_population``), "sequential" (one design after the other,
    ``kernels.cvt.simulate_kernel``: the reference of the population kernel; always used for
    complex X) or "auto": population from ``kernels.cvt.LANES`` designs on, sequential below,
    where a SIMD block would be mostly padding (one design costs ~1.6 sequential evaluations in
    a block of 8) and where goal attainment evaluates its single designs. The two kernels agree
    to within a few ulp on feasible designs (tests/kernels/test_cvt.py), so a design's
    objectives may differ in the last bits between a batch of >= LANES designs and a smaller one.
    """
    kernel = P.kernel if kernel is None else kernel
    if kernel not in KERNELS:
        raise ValueError(f"kernel must be one of {KERNELS}, got {kernel!r}")
    X = np.atleast_2d(X)
    dtype = np.complex128 if np.iscomplexobj(X) else np.float64
    X = np.ascontiguousarray(X, dtype=dtype)
    ns = n_steps(P)
    h = P.t_final / ns
    E, G1, G2 = propagators(P, h)
    out = np.empty((X.shape[0], 2), dtype=dtype)
    if kernel == "auto":
        kernel = "population" if X.shape[0] >= C.LANES else "sequential"
    run = C.simulate_population if (kernel == "population" and dtype == np.float64) else C.simulate_kernel
    run(X, _consts(P), np.asarray(P.x0, float), E, G1, G2, h, ns, out)
    return out


def sensitivities(X: np.ndarray, P: CVTParams, eps: float = 1e-30) -> np.ndarray:
    """dPhi/dp (N, 2, 6) from the forward sensitivity equations, CVT eqs. (28)-(29), by complex step.

    Each column j integrates x and dx/dp_j together (the complex part of the state is
    eps dx/dp_j); jump terms of theta_R are ignored, as in the plain CVT eq. (29).
    """
    X = np.atleast_2d(np.asarray(X, float))
    N = X.shape[0]
    Z = np.repeat(X[:, None, :], N_VAR, axis=1).astype(np.complex128)  # (N, 6, 6)
    for j in range(N_VAR):
        Z[:, j, j] += 1j * eps
    out = simulate(Z.reshape(N * N_VAR, N_VAR), P).reshape(N, N_VAR, 2)
    return np.transpose(out.imag / eps, (0, 2, 1))


# ---------------------------------------------------------------------------------------
# The model as a right-hand side (plain Python, one design) for the stiff reference solver. The
# equations are the kernels' own functions, run uncompiled (``py_func``): each is written once.

_theta_R = C.theta_R.py_func
_rotor_acceleration = C.rotor_acceleration.py_func
_phi1_integrand = C.phi1_integrand.py_func
_pi_control = C.pi_control.py_func


class PlantParams(NamedTuple):
    """The ``params`` of :func:`rhs` for one design: what depends only on the design p and on
    P, computed once (:func:`plant_params`), so that the solver's many calls stay cheap."""

    p1: float            # N, teeth of the pinion
    rL: float            # m N, the pitch diameter in Phi1's integrand (CVT eq. 15)
    r2: float            # 2 r in the dynamics (kernels.cvt.r_dynamics)
    pmu: float           # pi mu / N (CVT eq. 8)
    J1: float            # CVT eq. 18
    J2: float            # CVT eq. 19
    b1: float
    b2: float
    T_m: float
    T_L: float
    F: tuple             # the offset drive's matrices (fast_matrices), as nested tuples of floats
    B: tuple


def plant_params(p: np.ndarray, P: CVTParams) -> PlantParams:
    """:class:`PlantParams` of design p (6,) under P."""
    p1, p2 = float(p[0]), float(p[1])
    J1, J2 = (float(v) for v in C.inertias.py_func(np.asarray(p, float), P.rho, P.r_c, P.r_s))
    c = _consts(P)
    F, B = fast_matrices(P)
    return PlantParams(p1=p1, rL=p1 * p2, r2=float(C.r_dynamics.py_func(p1, p2, float(c[10]))),
                       pmu=math.pi * P.mu / p1, J1=J1, J2=J2, b1=P.b1, b2=P.b2, T_m=P.T_m, T_L=P.T_L,
                       F=tuple(map(tuple, F.tolist())), B=tuple(map(tuple, B.tolist())))


def rhs(t: float, x: np.ndarray, u: float, params: PlantParams) -> np.ndarray:
    """dx/dt (4,) of the CVT, CVT eqs. (16)-(22): x = [x1, x2, x3, x4] (rotor speed, motor
    current, offset, offset speed), u the motor voltage, ``params`` from :func:`plant_params`."""
    x1, x2, x3, x4 = float(x[0]), float(x[1]), float(x[2]), float(x[3])
    th = _theta_R(x1, t)
    cs, sn = math.cos(th), math.sin(th)
    q = params
    dx1 = _rotor_acceleration(x1, x3, x4, cs, sn, q.r2, q.pmu, q.J1, q.J2, q.b1, q.b2, q.T_m, q.T_L)
    (f00, f01, _), (f10, f11, _), _ = q.F      # drive y = [x2, x4, x3]: y' = F y + B [u, cos theta_R]
    (b00, _), (_, b11), _ = q.B
    return np.array([dx1, f00 * x2 + f01 * x4 + b00 * u, x4, f10 * x2 + f11 * x4 + b11 * cs])


def closed_loop_rhs(p: np.ndarray, P: CVTParams):
    """f(t, s) -> ds/dt (7,) of s = [x1, x2, x3, x4, z, I1, I2] for one design p (6,): the plant
    (:func:`rhs`) under the PI law, with the PI integral z and the objective integrands."""
    params = plant_params(p, P)
    kp, ki = float(p[4]), float(p[5])
    x_ref, q2 = P.x_ref, 0.5 if P.phi2_half else 1.0

    def f(t: float, s: np.ndarray) -> np.ndarray:
        x1, x3, z = float(s[0]), float(s[2]), float(s[4])
        u = _pi_control(x1, z, kp, ki, x_ref)
        L1 = _phi1_integrand(params.rL, x3, math.cos(_theta_R(x1, t)), params.p1)
        return np.concatenate([rhs(t, s[:4], u, params), [x_ref - x1, L1, q2 * u * u]])

    return f


def reference(p: np.ndarray, P: CVTParams, method: str = "Radau", rtol: float = 1e-10,
              atol: float = 1e-12, max_step: float = 0.01) -> np.ndarray:
    """[Phi1, Phi2] of one design by solve_ivp, restarted at every wrap of theta_R.

    The wraps (where sin theta_R jumps) happen when 2 x1 t - pi/2 crosses pi/2 + k pi, i.e.
    cos(2 x1 t - pi/2) = 0: a terminal event, after which integration restarts from the
    event state, so that the stiff solver never steps across a discontinuity.
    """
    from scipy.integrate import solve_ivp

    p = np.asarray(p, float)
    x = np.array([*P.x0[:1], P.x0[1], P.x0[2], P.x0[3], 0.0, 0.0, 0.0], float)

    f = closed_loop_rhs(p, P)

    def ev(t, x):
        return math.cos(2.0 * x[0] * t - 0.5 * math.pi)

    ev.terminal = True
    t = 0.0
    while t < P.t_final - 1e-12:
        sol = solve_ivp(f, (t, P.t_final), x, method=method, rtol=rtol, atol=atol, events=ev,
                        max_step=max_step)
        if not sol.success:
            raise RuntimeError(sol.message)
        t, x = sol.t[-1], sol.y[:, -1].copy()
        if sol.status == 1:  # stepped onto an event: nudge past it so it is not found again
            dt = 1e-9
            x = x + dt * f(t + dt, x)
            t += dt
    return x[5:7]
