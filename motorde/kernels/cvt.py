"""numba kernels of the pinion-rack CVT model (CVT eqs. 15-22), used by ``plants.cvt``.

Each equation of the model is written once, here, as a small function that both integrators
inline and that ``plants.cvt`` runs as plain Python (``.py_func``) for the stiff reference
solver:

=========================  ============================================================
function                   equation
=========================  ============================================================
``theta_R``                CVT eq. (22), theta_R = 1/2 arctan(tan(2 x1 t - pi/2)), wrapped
``inertias``               CVT eqs. (18)-(19), J1 and J2 of a design
``r_dynamics``             2 r in the dynamics: m N (CVT eq. 13) or the listed r (reading note 3)
``rotor_acceleration``     CVT eq. (16) with the efficiency eta of CVT eq. (8)
``phi1_integrand``         CVT eq. (15), the integrand of Phi1
``pi_control``             CVT eq. (14)'s PI law u = -Kp (x_ref - x1) - KI z
=========================  ============================================================

The offset drive y = [x2, x4, x3] (CVT eqs. 17 and 20) is linear with constant coefficients;
its matrices are ``plants.cvt.fast_matrices`` and arrive here as their exact propagators.

Two integrators of the same scheme (``plants.cvt`` module docstring: first-order-hold
exponential propagation of the offset drive, Heun with one extra correction for the rotor speed
x1 and the PI integral z, trapezoidal objective integrals), sharing one time step
(:func:`_step`):

=========================  ============================================================
kernel                     role
=========================  ============================================================
``simulate_kernel``        one design after the other, libm cos/sin, float64 or complex128
                           (complex step for the sensitivities of CVT eqs. 28-29); the
                           reference of the fast kernel, and the one for small batches
``simulate_population``    float64 only: the whole population in lockstep, states as rows
                           of a block with the inner loop over designs, cos/sin by
                           polynomials on the already wrapped angle, no branches in the
                           loop: it vectorises (SIMD)
=========================  ============================================================

Why the two differ, and by how much: their arithmetic is the same operation for operation (the
same :func:`_step`, so the same rounding), except that cos and sin of theta_R come from
:func:`sincos_wrapped` instead of libm. theta_R is wrapped to [-pi/4, pi/4] by CVT eq. (22)
itself, where the Taylor series used (to x^16 / x^17, remainder < 3e-18) is within a few units
in the last place of libm; the objectives then agree to ~1e-13 relative
(``tests/kernels/test_cvt.py``), five orders of magnitude inside the 0.1 % budget against the
Radau reference.

This module imports nothing of the project (the constants arrive as arrays, see
``plants.cvt._consts``).
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

# Taylor coefficients of cos and sin (exact reciprocals of factorials, rounded once)
_C2, _C4, _C6, _C8 = -1.0 / 2, 1.0 / math.factorial(4), -1.0 / math.factorial(6), 1.0 / math.factorial(8)
_C10, _C12, _C14, _C16 = (-1.0 / math.factorial(10), 1.0 / math.factorial(12), -1.0 / math.factorial(14),
                          1.0 / math.factorial(16))
_S3, _S5, _S7, _S9 = -1.0 / math.factorial(3), 1.0 / math.factorial(5), -1.0 / math.factorial(7), \
    1.0 / math.factorial(9)
_S11, _S13, _S15, _S17 = (-1.0 / math.factorial(11), 1.0 / math.factorial(13), -1.0 / math.factorial(15),
                          1.0 / math.factorial(17))


@njit(cache=True, inline="always")
def sincos_wrapped(x):
    """(cos x, sin x) for |x| <= pi/4 (plus rounding), by Horner on x^2: no call, so a loop
    over designs vectorises. Outside that range the series loses accuracy: only for theta_R."""
    x2 = x * x
    c = 1.0 + x2 * (_C2 + x2 * (_C4 + x2 * (_C6 + x2 * (_C8 + x2 * (_C10 + x2 * (_C12 + x2 * (_C14 + x2 * _C16)))))))
    s = x + x * x2 * (_S3 + x2 * (_S5 + x2 * (_S7 + x2 * (_S9 + x2 * (_S11 + x2 * (_S13 + x2 * (_S15 + x2 * _S17)))))))
    return c, s


@njit(cache=True, inline="always")
def _sincos(x, polynomial):
    """(cos x, sin x): :func:`sincos_wrapped` (the population kernel) or libm's."""
    if polynomial:
        return sincos_wrapped(x)
    return np.cos(x), np.sin(x)


# --- the model's equations ---------------------------------------------------------------

@njit(cache=True, inline="always")
def theta_R(x1, t):
    """CVT eq. (22): theta_R = 1/2 arctan(tan(2 x1 t - pi/2)), wrapped with the real part only
    (for a complex step, the plain sensitivity equation that ignores the jumps: reading note 5)."""
    a = 2.0 * x1 * t - 0.5 * np.pi
    k = np.floor(a.real / np.pi + 0.5)
    return 0.5 * (a - np.pi * k)


@njit(cache=True, inline="always")
def inertias(p, rho, r_c, r_s):
    """J1 (CVT eq. 18) and J2 (CVT eq. 19) of one design p (6,) = [N, m, h, e_max, Kp, KI]."""
    p1, p2, p3, p4 = p[0], p[1], p[2], p[3]
    J1 = rho * np.pi * p2**4 * (p1 + 2.0) ** 2 * p1 * p1 * p3 / 32.0
    J2 = rho * p3 / 4.0 * (3.0 * np.pi * r_c**4 - 32.0 / 3.0 * (p4 + p1 * p2) ** 4 - np.pi * r_s**4)
    return J1, J2


@njit(cache=True, inline="always")
def r_dynamics(p1, p2, r_fixed):
    """2 r in the dynamics: m N (CVT eq. 13), or twice the listed r = 0.0254 m of Sec. 3.1 when
    ``r_fixed`` > 0 (reading note 3)."""
    return 2.0 * r_fixed + 0.0 * p1 if r_fixed > 0.0 else p1 * p2


@njit(cache=True, inline="always")
def rotor_acceleration(x1, x3, x4, cs, sn, r2, pmu, J1, J2, b1, b2, Tm, TL):
    """dx1/dt, CVT eq. (16), with eta of CVT eq. (8) as in CVT eq. (5) (eta = 1 when mu = 0).

    cs, sn: cos and sin of theta_R; r2 = 2 r (:func:`r_dynamics`); pmu = pi mu / N."""
    A = 1.0 + 2.0 * x3 / r2 * cs
    eta = 1.0 - pmu * (1.0 + 1.0 / A)
    num = (A * eta * Tm + J1 * eta * A * (2.0 * x3 / r2) * sn * x1 * x1 - TL
           - (b2 + b1 * eta * A * A + J1 * eta * A * (2.0 * x4 / r2) * cs) * x1)
    return num / (J2 + J1 * eta * A * A)


@njit(cache=True, inline="always")
def phi1_integrand(rL, x3, cs, p1):
    """L1 of CVT eq. (15): (1/N)(m N + x3 cos theta_R)/(m N / 2 + x3 cos theta_R); rL = m N."""
    return (rL + x3 * cs) / (0.5 * rL + x3 * cs) / p1


@njit(cache=True, inline="always")
def pi_control(x1, z, kp, ki, x_ref):
    """The motor voltage u of the PI offset control (CVT eq. 14's p5 = Kp, p6 = KI), z = int (x_ref - x1)."""
    return -kp * (x_ref - x1) - ki * z


# --- the time step shared by both integrators ---------------------------------------------

@njit(cache=True, inline="always")
def _heun_pass(x1, z, f, u, w, x1p, zp, t1, h, hh, base1, base2, B10, B11, B20, B21, xr, p5, p6,
               r2, pmu, J1, J2, b1, b2, Tm, TL, polynomial):
    """One Heun pass from the predicted (x1p, zp): the drive at t1 under the first-order hold,
    then the trapezoidal x1 and z. Returns the corrected (x1, z)."""
    up = pi_control(x1p, zp, p5, p6, xr)
    cp, sp = _sincos(theta_R(x1p, t1), polynomial)
    du, dc = (up - u) / h, (cp - w) / h
    n1 = base1 + B10 * du + B11 * dc
    n2 = base2 + B20 * du + B21 * dc
    fp = rotor_acceleration(x1p, n2, n1, cp, sp, r2, pmu, J1, J2, b1, b2, Tm, TL)
    return x1 + hh * (f + fp), z + hh * ((xr - x1) + (xr - x1p))


@njit(cache=True, inline="always")
def _step(x1, z, y0, y1, y2, u, w, f, t1, h, hh, M, xr, p1, p5, p6, rL, r2, pmu, J1, J2, b1, b2, Tm, TL,
          polynomial):
    """One step of one design, from t1 - h to t1: explicit Euler predicts x1 and z, two Heun
    passes correct them, and the drive y = [x2, x4, x3] is propagated exactly under the
    first-order hold of w = [u, cos theta_R]; M = (E, G1, G2) of ``plants.cvt.propagators``,
    row by row, as 21 floats. Returns the new (x1, z, y0, y1, y2, u, cos theta_R, dx1/dt, L1, u^2)."""
    E00, E01, E02, E10, E11, E12, E20, E21, E22, A00, A01, A10, A11, A20, A21, B00, B01, B10, B11, B20, B21 = M
    # the first five terms of each propagator row are the same in every pass
    base0 = E00 * y0 + E01 * y1 + E02 * y2 + A00 * u + A01 * w
    base1 = E10 * y0 + E11 * y1 + E12 * y2 + A10 * u + A11 * w
    base2 = E20 * y0 + E21 * y1 + E22 * y2 + A20 * u + A21 * w
    x1p = x1 + h * f
    zp = z + h * (xr - x1)
    # predict, then correct once (Heun); two calls rather than a loop, so that the population
    # kernel's loop over designs stays the innermost one, which is what the vectoriser handles
    x1p, zp = _heun_pass(x1, z, f, u, w, x1p, zp, t1, h, hh, base1, base2, B10, B11, B20, B21, xr, p5, p6,
                         r2, pmu, J1, J2, b1, b2, Tm, TL, polynomial)
    x1p, zp = _heun_pass(x1, z, f, u, w, x1p, zp, t1, h, hh, base1, base2, B10, B11, B20, B21, xr, p5, p6,
                         r2, pmu, J1, J2, b1, b2, Tm, TL, polynomial)
    up = pi_control(x1p, zp, p5, p6, xr)
    cp, sp = _sincos(theta_R(x1p, t1), polynomial)
    du, dc = (up - u) / h, (cp - w) / h
    n0 = base0 + B00 * du + B01 * dc
    n1 = base1 + B10 * du + B11 * dc
    n2 = base2 + B20 * du + B21 * dc
    f_new = rotor_acceleration(x1p, n2, n1, cp, sp, r2, pmu, J1, J2, b1, b2, Tm, TL)
    L = phi1_integrand(rL, n2, cp, p1)
    return x1p, zp, n0, n1, n2, up, cp, f_new, L, up * up


@njit(cache=True, inline="always")
def _start(x1, z, y1, y2, xr, p1, p5, p6, rL, r2, pmu, J1, J2, b1, b2, Tm, TL, polynomial):
    """u, cos theta_R, dx1/dt, L1 and u^2 at t = 0."""
    u = pi_control(x1, z, p5, p6, xr)
    cs, sn = _sincos(theta_R(x1, 0.0), polynomial)
    f = rotor_acceleration(x1, y2, y1, cs, sn, r2, pmu, J1, J2, b1, b2, Tm, TL)
    return u, cs, f, phi1_integrand(rL, y2, cs, p1), u * u


@njit(cache=True, inline="always")
def _propagator_floats(E, G1, G2):
    """(E, G1, G2) row by row as the 21 floats of :func:`_step`'s M."""
    return (E[0, 0], E[0, 1], E[0, 2], E[1, 0], E[1, 1], E[1, 2], E[2, 0], E[2, 1], E[2, 2],
            G1[0, 0], G1[0, 1], G1[1, 0], G1[1, 1], G1[2, 0], G1[2, 1],
            G2[0, 0], G2[0, 1], G2[1, 0], G2[1, 1], G2[2, 0], G2[2, 1])


# --- the two integrators -------------------------------------------------------------------

@njit(cache=True)
def simulate_kernel(X, c, x0, E, G1, G2, h, n_steps, out):
    """Integrate every design of X (N, 6) over [0, n_steps h]; out (N, 2) <- [int L1, q2 int u^2].

    X may be float64 or complex128 (complex step). Non-finite or non-physical runs (J2 <= 0,
    rotor inertia or A crossing zero) give NaN.
    """
    b1, b2, Tm, TL, xr, rho, rc, rs, mu, q2, r_fixed = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10]
    M = _propagator_floats(E, G1, G2)
    hh = 0.5 * h
    for k in range(X.shape[0]):
        p = X[k]
        p1, p2, p5, p6 = p[0], p[1], p[4], p[5]
        J1, J2 = inertias(p, rho, rc, rs)
        if J2.real <= 0.0:
            out[k, 0] = np.nan
            out[k, 1] = np.nan
            continue
        rL = p1 * p2
        r2 = r_dynamics(p1, p2, r_fixed)
        pmu = np.pi * mu / p1
        x1 = x0[0] + 0.0 * p1
        # drive y = [x2, x4, x3]
        y0 = x0[1] + 0.0 * p1
        y1 = x0[3] + 0.0 * p1
        y2 = x0[2] + 0.0 * p1
        z = 0.0 * p1
        u, w, f, Ln, un2 = _start(x1, z, y1, y2, xr, p1, p5, p6, rL, r2, pmu, J1, J2, b1, b2, Tm, TL, False)
        I1 = 0.0 * p1
        I2 = 0.0 * p1
        ok = True
        for s in range(n_steps):
            x1, z, y0, y1, y2, u, w, f, L, u2 = _step(x1, z, y0, y1, y2, u, w, f, (s + 1) * h, h, hh, M, xr,
                                                      p1, p5, p6, rL, r2, pmu, J1, J2, b1, b2, Tm, TL, False)
            I1 += hh * (Ln + L)
            I2 += hh * (un2 + u2)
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


LANES = 8  # designs per SIMD block (8 float64 = one AVX-512 register, two AVX2 ones)

# rows of a block of simulate_population: the states, then the per-design constants
_S_X1, _S_Z, _S_Y0, _S_Y1, _S_Y2, _S_U, _S_W1, _S_F, _S_LN, _S_UN2, _S_I1, _S_I2, _S_OK = range(13)
_K_P1, _K_P5, _K_P6, _K_J1, _K_J2, _K_R2, _K_RL, _K_PMU = range(13, 21)
_ROWS = 21


@njit(cache=True, error_model="numpy")
def simulate_population(X, c, x0, E, G1, G2, h, n_steps, out):
    """``simulate_kernel`` for float64 X (N, 6), all designs in lockstep; out (N, 2).

    Structure of arrays: each block of LANES designs holds its states and per-design constants
    as rows (``_S_*``, ``_K_*``), and every time step is one branch-free loop over the designs
    of a block, which the compiler vectorises (the rows sit at constant offsets, so it needs no
    run-time overlap checks). A design that leaves the physical range (J2 <= 0 at the start,
    |x1| >= 1e6 or |x3| >= 1e3 at some step) keeps being integrated with the others but is
    flagged (row ``_S_OK`` = 0) and reported as NaN, as ``simulate_kernel`` reports it.
    ``error_model="numpy"``: a flagged design may divide by zero, which must give inf/NaN,
    not raise.
    """
    N = X.shape[0]
    nb = (N + LANES - 1) // LANES
    b1, b2, Tm, TL, xr, rho, rc, rs, mu, q2, r_fixed = c[0], c[1], c[2], c[3], c[4], c[5], c[6], c[7], c[8], c[9], c[10]
    # padding lanes (p = 1, J1 = J2 = 1) are integrated too and discarded
    S = np.ones((nb, _ROWS * LANES))
    S[:, _S_I1 * LANES:(_S_I2 + 1) * LANES] = 0.0  # the two objective integrals (adjacent rows)
    M = _propagator_floats(E, G1, G2)
    hh = 0.5 * h
    for i in range(N):
        b, l = divmod(i, LANES)
        p1, p2, p5, p6 = X[i, 0], X[i, 1], X[i, 4], X[i, 5]
        J1, J2 = inertias(X[i], rho, rc, rs)
        rL = p1 * p2
        r2 = r_dynamics(p1, p2, r_fixed)
        pmu = np.pi * mu / p1
        x1, y0, y1, y2, z = x0[0] + 0.0 * p1, x0[1] + 0.0 * p1, x0[3] + 0.0 * p1, x0[2] + 0.0 * p1, 0.0 * p1
        u, w, f, Ln, un2 = _start(x1, z, y1, y2, xr, p1, p5, p6, rL, r2, pmu, J1, J2, b1, b2, Tm, TL, True)
        for row, v in ((_S_X1, x1), (_S_Z, z), (_S_Y0, y0), (_S_Y1, y1), (_S_Y2, y2), (_S_U, u), (_S_W1, w),
                       (_S_F, f), (_S_LN, Ln), (_S_UN2, un2), (_S_OK, 1.0 if J2 > 0.0 else 0.0),
                       (_K_P1, p1), (_K_P5, p5), (_K_P6, p6), (_K_J1, J1), (_K_J2, J2), (_K_R2, r2),
                       (_K_RL, rL), (_K_PMU, pmu)):
            S[b, row * LANES + l] = v
    for b in range(nb):
        _advance(S[b], n_steps, h, hh, M, xr, b1, b2, Tm, TL)
    for i in range(N):
        b, l = divmod(i, LANES)
        if S[b, _S_OK * LANES + l] != 0.0:
            out[i, 0] = S[b, _S_I1 * LANES + l]
            out[i, 1] = q2 * S[b, _S_I2 * LANES + l]
        else:
            out[i, 0] = np.nan
            out[i, 1] = np.nan


@njit(cache=True, error_model="numpy")
def _advance(S, n_steps, h, hh, M, xr, b1, b2, Tm, TL):
    """All n_steps steps of one block of LANES designs (its rows in S): :func:`_step` for every
    design of the block, the designs as the innermost loop, of constant trip count LANES."""
    for s in range(n_steps):
        t1 = (s + 1) * h
        for i in range(LANES):
            x1, z, y0, y1, y2, u, w, f, L, u2 = _step(
                S[_S_X1 * LANES + i], S[_S_Z * LANES + i], S[_S_Y0 * LANES + i], S[_S_Y1 * LANES + i],
                S[_S_Y2 * LANES + i], S[_S_U * LANES + i], S[_S_W1 * LANES + i], S[_S_F * LANES + i], t1, h, hh, M,
                xr, S[_K_P1 * LANES + i], S[_K_P5 * LANES + i], S[_K_P6 * LANES + i], S[_K_RL * LANES + i],
                S[_K_R2 * LANES + i], S[_K_PMU * LANES + i], S[_K_J1 * LANES + i], S[_K_J2 * LANES + i],
                b1, b2, Tm, TL, True)
            good = (abs(x1) < 1e6) & (abs(y2) < 1e3)
            S[_S_I1 * LANES + i] = S[_S_I1 * LANES + i] + hh * (S[_S_LN * LANES + i] + L)
            S[_S_I2 * LANES + i] = S[_S_I2 * LANES + i] + hh * (S[_S_UN2 * LANES + i] + u2)
            S[_S_X1 * LANES + i], S[_S_Z * LANES + i], S[_S_Y0 * LANES + i], S[_S_Y1 * LANES + i] = x1, z, y0, y1
            S[_S_Y2 * LANES + i], S[_S_U * LANES + i], S[_S_W1 * LANES + i], S[_S_F * LANES + i] = y2, u, w, f
            S[_S_LN * LANES + i], S[_S_UN2 * LANES + i] = L, u2
            S[_S_OK * LANES + i] = S[_S_OK * LANES + i] if good else 0.0
