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
in the stiff mode, so h = 1 ms is enough for 0.1 % on Phi1 and Phi2 (tests/test_cvt_plant.py).

The kernel is written type-generically so that numba compiles a complex128 version too:
running it with p + i eps e_j gives the forward sensitivities of CVT eqs. (28)-(29)
(complex-step: f_x s + f_p evaluated exactly); theta_R's wrap uses the real part only, which
is precisely the "plain" sensitivity equation that ignores the jump terms (reading note 5).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numba import njit
from scipy.linalg import expm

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


def propagators(P: CVTParams, h: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """E = exp(hF) (3,3); G1, G2 (3,2): y(h) = E y0 + G1 w0 + G2 (w1 - w0)/h (first-order hold)."""
    F, B = fast_matrices(P)
    Z = np.zeros((7, 7))
    Z[:3, :3] = F
    Z[:3, 3:5] = B
    Z[3:5, 5:7] = np.eye(2)
    X = expm(Z * h)
    return X[:3, :3].copy(), X[:3, 3:5].copy(), X[:3, 5:7].copy()


@njit(cache=True)
def _theta_R(x1, t):
    """CVT eq. (22): theta_R = 1/2 arctan(tan(2 x1 t - pi/2)), wrapped with the real part only."""
    a = 2.0 * x1 * t - 0.5 * np.pi
    k = np.floor(a.real / np.pi + 0.5)
    return 0.5 * (a - np.pi * k)


@njit(cache=True)
def _f1(x1, x3, x4, t, p1, p2, J1, J2, c):
    """Rotor acceleration, CVT eq. (16) (eta from CVT eq. 8 as in CVT eq. 5; eta = 1 when mu = 0)."""
    b1, b2, Tm, TL, mu = c[0], c[1], c[2], c[3], c[8]
    th = _theta_R(x1, t)
    cs, sn = np.cos(th), np.sin(th)
    r2 = p1 * p2  # 2 r (CVT eq. 13)
    if c[10] > 0.0:  # reading note 3: r = 0.0254 m of Sec. 3.1 in the dynamics instead of m N / 2
        r2 = 2.0 * c[10] + 0.0 * p1
    A = 1.0 + 2.0 * x3 / r2 * cs
    eta = 1.0 - np.pi * mu / p1 * (1.0 + 1.0 / A)
    num = (A * eta * Tm + J1 * eta * A * (2.0 * x3 / r2) * sn * x1 * x1 - TL
           - (b2 + b1 * eta * A * A + J1 * eta * A * (2.0 * x4 / r2) * cs) * x1)
    return num / (J2 + J1 * eta * A * A)


@njit(cache=True)
def _L1(x1, x3, t, p1, p2):
    """Phi1 integrand, CVT eq. (15): (1/p1)(p1 p2 + x3 cos)/(p1 p2 / 2 + x3 cos)."""
    cs = np.cos(_theta_R(x1, t))
    r2 = p1 * p2
    return (r2 + x3 * cs) / (0.5 * r2 + x3 * cs) / p1


@njit(cache=True)
def inertias(p, rho, r_c, r_s):
    """J1 (CVT eq. 18) and J2 (CVT eq. 19) of one design p (6,)."""
    p1, p2, p3, p4 = p[0], p[1], p[2], p[3]
    J1 = rho * np.pi * p2**4 * (p1 + 2.0) ** 2 * p1 * p1 * p3 / 32.0
    J2 = rho * p3 / 4.0 * (3.0 * np.pi * r_c**4 - 32.0 / 3.0 * (p4 + p1 * p2) ** 4 - np.pi * r_s**4)
    return J1, J2


@njit(cache=True)
def simulate_kernel(X, c, x0, E, G1, G2, h, n_steps, out):
    """Integrate every design of X (N, 6) over [0, n_steps h]; out (N, 2) <- [int L1, q2 int u^2].

    X may be float64 or complex128 (complex step). Non-finite or non-physical runs (J2 <= 0,
    rotor inertia or A crossing zero) give NaN.
    """
    xr, rho, rc, rs, q2 = c[4], c[5], c[6], c[7], c[9]
    for k in range(X.shape[0]):
        p = X[k]
        p1, p2, p5, p6 = p[0], p[1], p[4], p[5]
        J1, J2 = inertias(p, rho, rc, rs)
        if J2.real <= 0.0:
            out[k, 0] = np.nan
            out[k, 1] = np.nan
            continue
        x1 = x0[0] + 0.0 * p1
        # fast vector y = [x2, x4, x3]
        y0 = x0[1] + 0.0 * p1
        y1 = x0[3] + 0.0 * p1
        y2 = x0[2] + 0.0 * p1
        z = 0.0 * p1
        t = 0.0
        u = -p5 * (xr - x1) - p6 * z
        w1 = np.cos(_theta_R(x1, t))
        f = _f1(x1, y2, y1, t, p1, p2, J1, J2, c)
        Ln = _L1(x1, y2, t, p1, p2)
        un2 = u * u
        I1 = 0.0 * p1
        I2 = 0.0 * p1
        ok = True
        for s in range(n_steps):
            t1 = (s + 1) * h
            # predictor (explicit Euler) for the slow states
            x1p = x1 + h * f
            zp = z + h * (xr - x1)
            for it in range(2):  # predict, then correct once (Heun)
                up = -p5 * (xr - x1p) - p6 * zp
                cp = np.cos(_theta_R(x1p, t1))
                du, dc = (up - u) / h, (cp - w1) / h
                n0 = E[0, 0] * y0 + E[0, 1] * y1 + E[0, 2] * y2 + G1[0, 0] * u + G1[0, 1] * w1 + G2[0, 0] * du + G2[0, 1] * dc
                n1 = E[1, 0] * y0 + E[1, 1] * y1 + E[1, 2] * y2 + G1[1, 0] * u + G1[1, 1] * w1 + G2[1, 0] * du + G2[1, 1] * dc
                n2 = E[2, 0] * y0 + E[2, 1] * y1 + E[2, 2] * y2 + G1[2, 0] * u + G1[2, 1] * w1 + G2[2, 0] * du + G2[2, 1] * dc
                fp = _f1(x1p, n2, n1, t1, p1, p2, J1, J2, c)
                x1c = x1 + 0.5 * h * (f + fp)
                zc = z + 0.5 * h * ((xr - x1) + (xr - x1p))
                x1p, zp = x1c, zc
            up = -p5 * (xr - x1p) - p6 * zp
            cp = np.cos(_theta_R(x1p, t1))
            du, dc = (up - u) / h, (cp - w1) / h
            n0 = E[0, 0] * y0 + E[0, 1] * y1 + E[0, 2] * y2 + G1[0, 0] * u + G1[0, 1] * w1 + G2[0, 0] * du + G2[0, 1] * dc
            n1 = E[1, 0] * y0 + E[1, 1] * y1 + E[1, 2] * y2 + G1[1, 0] * u + G1[1, 1] * w1 + G2[1, 0] * du + G2[1, 1] * dc
            n2 = E[2, 0] * y0 + E[2, 1] * y1 + E[2, 2] * y2 + G1[2, 0] * u + G1[2, 1] * w1 + G2[2, 0] * du + G2[2, 1] * dc
            x1, z, y0, y1, y2, u, w1, t = x1p, zp, n0, n1, n2, up, cp, t1
            f = _f1(x1, y2, y1, t, p1, p2, J1, J2, c)
            L = _L1(x1, y2, t, p1, p2)
            u2 = u * u
            I1 += 0.5 * h * (Ln + L)
            I2 += 0.5 * h * (un2 + u2)
            Ln, un2 = L, u2
            if not (abs(x1.real) < 1e6 and abs(y2.real) < 1e3):
                ok = False
                break
        if ok:
            out[k, 0] = I1
            out[k, 1] = q2 * I2
        else:
            out[k, 0] = np.nan
            out[k, 1] = np.nan


def n_steps(P: CVTParams) -> int:
    return int(round(P.t_final / P.dt))


def simulate(X: np.ndarray, P: CVTParams) -> np.ndarray:
    """Un-normalised objectives [Phi1, Phi2] (N, 2) of designs X (N, 6) (float or complex)."""
    X = np.atleast_2d(X)
    dtype = np.complex128 if np.iscomplexobj(X) else np.float64
    X = np.ascontiguousarray(X, dtype=dtype)
    ns = n_steps(P)
    h = P.t_final / ns
    E, G1, G2 = propagators(P, h)
    out = np.empty((X.shape[0], 2), dtype=dtype)
    simulate_kernel(X, _consts(P), np.asarray(P.x0, float), E, G1, G2, h, ns, out)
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
# Reference right-hand side (plain numpy, one design) for solve_ivp cross-checks.

def rhs(t: float, x: np.ndarray, p: np.ndarray, P: CVTParams) -> np.ndarray:
    """dx/dt of x = [x1, x2, x3, x4, z, I1, I2] (7,) for one design p (6,), CVT eqs. (16)-(22)."""
    x1, x2, x3, x4, z = x[:5]
    p1, p2, p5, p6 = p[0], p[1], p[4], p[5]
    J1, J2 = inertias(np.asarray(p, float), P.rho, P.r_c, P.r_s)
    c = _consts(P)
    d = P.d
    u = -p5 * (P.x_ref - x1) - p6 * z
    th = float(_theta_R(x1, t))
    Q = (P.T_m / P.r_p) * math.tan(math.radians(P.phi_deg))
    dx1 = float(_f1(x1, x3, x4, t, p1, p2, J1, J2, c))
    dx2 = (u - (P.n * P.K_b / d) * x4 - P.R_m * x2) / P.L
    dx4 = ((P.n * P.K_f / d) * x2 - (P.b_l + P.b_c / (P.r_p * d)) * x4 - Q * math.cos(th)) / (P.M + P.J_eq / d**2)
    L1 = float(_L1(x1, x3, t, p1, p2))
    q2 = 0.5 if P.phi2_half else 1.0
    return np.array([dx1, dx2, x4, dx4, P.x_ref - x1, L1, q2 * u * u])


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

    def ev(t, x, *_):
        return math.cos(2.0 * x[0] * t - 0.5 * math.pi)

    ev.terminal = True
    t = 0.0
    while t < P.t_final - 1e-12:
        sol = solve_ivp(rhs, (t, P.t_final), x, method=method, rtol=rtol, atol=atol, args=(p, P),
                        events=ev, max_step=max_step)
        if not sol.success:
            raise RuntimeError(sol.message)
        t, x = sol.t[-1], sol.y[:, -1].copy()
        if sol.status == 1:  # stepped onto an event: nudge past it so it is not found again
            dt = 1e-9
            x = x + dt * rhs(t + dt, x, p, P)
            t += dt
    return x[5:7]
