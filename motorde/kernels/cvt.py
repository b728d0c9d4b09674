"""numba kernels of the pinion-rack CVT model (CVT eqs. 16-22), used by ``plants.cvt``.

Two integrators of the same scheme (``plants.cvt`` module docstring: first-order-hold
exponential propagation of the linear offset drive y = [x2, x4, x3], Heun with one extra
correction for the rotor speed x1 and the PI integral z, trapezoidal objective integrals):

=========================  ============================================================
kernel                     role
=========================  ============================================================
``simulate_kernel``        one design after the other, libm cos/sin, float64 or complex128
                           (complex step for the sensitivities of CVT eqs. 28-29); the
                           reference of the fast kernel and the benchmark baseline
``simulate_population``    float64 only: the whole population in lockstep, states as (N,)
                           arrays with the inner loop over designs, cos/sin by polynomials
                           on the already wrapped angle, no branches in the loop: it
                           vectorises (SIMD) and is what ``plants.cvt.simulate`` runs
=========================  ============================================================

Why the two differ, and by how much: the arithmetic of ``simulate_population`` is that of
``simulate_kernel`` operation for operation (same order, so the same rounding), except that
cos and sin of theta_R come from :func:`sincos_wrapped` instead of libm. theta_R is wrapped to
[-pi/4, pi/4] by CVT eq. (22) itself, where the Taylor series used (to x^16 / x^17, remainder
< 3e-18) is within a few units in the last place of libm; the objectives then agree to ~1e-13
relative (``tests/kernels/test_cvt_kernels.py``), five orders of magnitude inside the 0.1 %
budget against the Radau reference.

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
    r2 = p1 * p2  # 2 r (eq. 13)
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


@njit(cache=True, inline="always")
def _f1_hoisted(x1, x3, x4, cs, sn, r2, pmu, J1, J2, b1, b2, Tm, TL):
    """:func:`f1_rotor` with 2 r and pi mu / p1 precomputed per design (same operations, same
    order: ``np.pi * mu / p1`` is evaluated as (pi mu) / p1 there too)."""
    A = 1.0 + 2.0 * x3 / r2 * cs
    eta = 1.0 - pmu * (1.0 + 1.0 / A)
    num = (A * eta * Tm + J1 * eta * A * (2.0 * x3 / r2) * sn * x1 * x1 - TL
           - (b2 + b1 * eta * A * A + J1 * eta * A * (2.0 * x4 / r2) * cs) * x1)
    return num / (J2 + J1 * eta * A * A)


@njit(cache=True, inline="always")
def _theta_wrapped(x1, t):
    """:func:`_theta_R` for float64, inlined so that the loop over designs holds no call."""
    a = 2.0 * x1 * t - 0.5 * np.pi
    k = np.floor(a / np.pi + 0.5)
    return 0.5 * (a - np.pi * k)


LANES = 8  # designs per SIMD block (8 float64 = one AVX-512 register, two AVX2 ones)

# rows of the per-design constant block K and of the state block S of simulate_population
_K_P1, _K_P5, _K_P6, _K_J1, _K_J2, _K_R2, _K_RL, _K_PMU = range(13, 21)
_S_X1, _S_Z, _S_Y0, _S_Y1, _S_Y2, _S_U, _S_W1, _S_F, _S_LN, _S_UN2, _S_I1, _S_I2, _S_OK = range(13)


@njit(cache=True, error_model="numpy")
def simulate_population(X, c, x0, E, G1, G2, h, n_steps, out):
    """``simulate_kernel`` for float64 X (N, 6), all designs in lockstep; out (N, 2).

    Structure of arrays: the per-design constants are the rows of K (8, N) and the states the
    rows of S (13, N), and every time step is one branch-free loop over the designs, which the
    compiler vectorises (two blocks, rather than one array per quantity, so that it needs few
    run-time overlap checks). A design that leaves the physical range (J2 <= 0 at the start,
    |x1| >= 1e6 or |x3| >= 1e3 at some step) keeps being integrated with the others but is
    flagged (S[_S_OK] = 0) and reported as NaN, as ``simulate_kernel`` reports it.
    ``error_model="numpy"``: a flagged design may divide by zero, which must give inf/NaN,
    not raise.
    """
    N = X.shape[0]
    nb = (N + LANES - 1) // LANES
    xr, rho, rc, rs, q2 = c[4], c[5], c[6], c[7], c[9]
    b1, b2, Tm, TL, mu, r_fixed = c[0], c[1], c[2], c[3], c[8], c[10]
    # one block per LANES designs: rows 0-12 states, rows 13-20 per-design constants; padding
    # lanes (p = 1, J1 = J2 = 1) are integrated too and discarded
    S = np.ones((nb, 21 * LANES))
    S[:, _S_I1 * LANES:(_S_I2 + 1) * LANES] = 0.0  # the two objective integrals (adjacent rows)
    E00, E01, E02, E10, E11, E12 = E[0, 0], E[0, 1], E[0, 2], E[1, 0], E[1, 1], E[1, 2]
    E20, E21, E22 = E[2, 0], E[2, 1], E[2, 2]
    A00, A01, A10, A11, A20, A21 = G1[0, 0], G1[0, 1], G1[1, 0], G1[1, 1], G1[2, 0], G1[2, 1]
    B00, B01, B10, B11, B20, B21 = G2[0, 0], G2[0, 1], G2[1, 0], G2[1, 1], G2[2, 0], G2[2, 1]
    hh = 0.5 * h
    for i in range(N):
        b, l = divmod(i, LANES)
        p1, p2, p5, p6 = X[i, 0], X[i, 1], X[i, 4], X[i, 5]
        J1, J2 = inertias(X[i], rho, rc, rs)
        rL = p1 * p2
        r2 = 2.0 * r_fixed + 0.0 * p1 if r_fixed > 0.0 else rL
        pmu = np.pi * mu / p1
        S[b, _K_P1 * LANES + l], S[b, _K_P5 * LANES + l], S[b, _K_P6 * LANES + l], S[b, _K_J1 * LANES + l], S[b, _K_J2 * LANES + l] = p1, p5, p6, J1, J2
        S[b, _K_R2 * LANES + l], S[b, _K_RL * LANES + l], S[b, _K_PMU * LANES + l] = r2, rL, pmu
        x1 = x0[0] + 0.0 * p1
        y0 = x0[1] + 0.0 * p1
        y1 = x0[3] + 0.0 * p1
        y2 = x0[2] + 0.0 * p1
        z = 0.0 * p1
        u = -p5 * (xr - x1) - p6 * z
        cs, sn = sincos_wrapped(_theta_wrapped(x1, 0.0))
        S[b, _S_X1 * LANES + l], S[b, _S_Z * LANES + l], S[b, _S_Y0 * LANES + l], S[b, _S_Y1 * LANES + l], S[b, _S_Y2 * LANES + l], S[b, _S_U * LANES + l] = x1, z, y0, y1, y2, u
        S[b, _S_W1 * LANES + l] = cs
        S[b, _S_F * LANES + l] = _f1_hoisted(x1, y2, y1, cs, sn, r2, pmu, J1, J2, b1, b2, Tm, TL)
        S[b, _S_LN * LANES + l] = (rL + y2 * cs) / (0.5 * rL + y2 * cs) / p1
        S[b, _S_UN2 * LANES + l] = u * u
        S[b, _S_OK * LANES + l] = 1.0 if J2 > 0.0 else 0.0
    for b in range(nb):
        _advance(S[b], n_steps, h, hh, xr, b1, b2, Tm, TL, E00, E01, E02, E10, E11, E12, E20, E21, E22,
                 A00, A01, A10, A11, A20, A21, B00, B01, B10, B11, B20, B21)
    for i in range(N):
        b, l = divmod(i, LANES)
        if S[b, _S_OK * LANES + l] != 0.0:
            out[i, 0] = S[b, _S_I1 * LANES + l]
            out[i, 1] = q2 * S[b, _S_I2 * LANES + l]
        else:
            out[i, 0] = np.nan
            out[i, 1] = np.nan


@njit(cache=True, error_model="numpy")
def _advance(S, n_steps, h, hh, xr, b1, b2, Tm, TL, E00, E01, E02, E10, E11, E12, E20, E21, E22,
             A00, A01, A10, A11, A20, A21, B00, B01, B10, B11, B20, B21):
    """All n_steps steps of one block of LANES designs, S (13, LANES), K (8, LANES) (the loop
    body of ``simulate_kernel``). The inner loop has the constant trip count LANES and the rows
    sit at constant offsets, so the vectoriser needs no run-time overlap checks."""
    for s in range(n_steps):
        t1 = (s + 1) * h
        for i in range(LANES):
            x1i, zi, fi, ui, wi = S[_S_X1 * LANES + i], S[_S_Z * LANES + i], S[_S_F * LANES + i], S[_S_U * LANES + i], S[_S_W1 * LANES + i]
            a5, a6 = S[_K_P5 * LANES + i], S[_K_P6 * LANES + i]
            r2i, pmui, J1i, J2i = S[_K_R2 * LANES + i], S[_K_PMU * LANES + i], S[_K_J1 * LANES + i], S[_K_J2 * LANES + i]
            y0, y1, y2 = S[_S_Y0 * LANES + i], S[_S_Y1 * LANES + i], S[_S_Y2 * LANES + i]
            # the first five terms of each propagator row are the same in every pass below
            base0 = E00 * y0 + E01 * y1 + E02 * y2 + A00 * ui + A01 * wi
            base1 = E10 * y0 + E11 * y1 + E12 * y2 + A10 * ui + A11 * wi
            base2 = E20 * y0 + E21 * y1 + E22 * y2 + A20 * ui + A21 * wi
            x1p = x1i + h * fi
            zp = zi + h * (xr - x1i)
            # predict, then correct once (Heun); the two passes written out so that this loop
            # over designs is the innermost one, which is what the vectoriser handles
            up = -a5 * (xr - x1p) - a6 * zp
            cp, sp = sincos_wrapped(_theta_wrapped(x1p, t1))
            du, dc = (up - ui) / h, (cp - wi) / h
            n1 = base1 + B10 * du + B11 * dc
            n2 = base2 + B20 * du + B21 * dc
            fp = _f1_hoisted(x1p, n2, n1, cp, sp, r2i, pmui, J1i, J2i, b1, b2, Tm, TL)
            x1c = x1i + hh * (fi + fp)
            zc = zi + hh * ((xr - x1i) + (xr - x1p))
            x1p, zp = x1c, zc
            up = -a5 * (xr - x1p) - a6 * zp
            cp, sp = sincos_wrapped(_theta_wrapped(x1p, t1))
            du, dc = (up - ui) / h, (cp - wi) / h
            n1 = base1 + B10 * du + B11 * dc
            n2 = base2 + B20 * du + B21 * dc
            fp = _f1_hoisted(x1p, n2, n1, cp, sp, r2i, pmui, J1i, J2i, b1, b2, Tm, TL)
            x1c = x1i + hh * (fi + fp)
            zc = zi + hh * ((xr - x1i) + (xr - x1p))
            x1p, zp = x1c, zc
            up = -a5 * (xr - x1p) - a6 * zp
            cp, sp = sincos_wrapped(_theta_wrapped(x1p, t1))
            du, dc = (up - ui) / h, (cp - wi) / h
            n0 = base0 + B00 * du + B01 * dc
            n1 = base1 + B10 * du + B11 * dc
            n2 = base2 + B20 * du + B21 * dc
            f_new = _f1_hoisted(x1p, n2, n1, cp, sp, r2i, pmui, J1i, J2i, b1, b2, Tm, TL)
            rL = S[_K_RL * LANES + i]
            L = (rL + n2 * cp) / (0.5 * rL + n2 * cp) / S[_K_P1 * LANES + i]
            u2 = up * up
            good = (abs(x1p) < 1e6) & (abs(n2) < 1e3)
            S[_S_I1 * LANES + i] = S[_S_I1 * LANES + i] + hh * (S[_S_LN * LANES + i] + L)
            S[_S_I2 * LANES + i] = S[_S_I2 * LANES + i] + hh * (S[_S_UN2 * LANES + i] + u2)
            S[_S_X1 * LANES + i], S[_S_Z * LANES + i], S[_S_Y0 * LANES + i], S[_S_Y1 * LANES + i], S[_S_Y2 * LANES + i] = x1p, zp, n0, n1, n2
            S[_S_U * LANES + i], S[_S_W1 * LANES + i], S[_S_F * LANES + i], S[_S_LN * LANES + i], S[_S_UN2 * LANES + i] = up, cp, f_new, L, u2
            S[_S_OK * LANES + i] = S[_S_OK * LANES + i] if good else 0.0
