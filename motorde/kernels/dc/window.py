"""The window problem of the DC motor (Definition 2): J1, J2 (DC eqs. 3-12), the constraints g1-g4
(DC eqs. 15-18) and the violation of a population of p_bar candidates.

``evaluate_window`` goes candidate by candidate (the Exp 4 window problem of
``problems.dc_window``, engine "numba"); ``evaluate_window_simd`` evaluates CHUNK candidates in
lockstep (structure of arrays, vectorised), with the same operations in the same order per
candidate, so the same floats (tests/kernels/test_dc_simd.py, test_dc_simd_constraints.py).
``window_problem`` builds W, the window problem of the whole run, as the tuple of these arguments,
and ``evaluate_rows`` evaluates a population on it.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from motorde.kernels.dc.codes import ACC_MODEL, D, JIT, N_CON, VM_COUNT
from motorde.kernels.dc.control import control_u, control_with, eq28_filter, window_acceleration


# --- the window evaluation in lockstep (structure of arrays) -------------------------------

# A chunk of the buffer: up to CHUNK candidates as the columns of rows of CHUNK floats. Its
# loops run over the number of candidates, known only at run time, which LLVM vectorises (AVX2
# here) with a scalar tail; over a constant 8 it unrolled the small loops completely and left
# them scalar, and padded 25 candidates to 32.
CHUNK = 32
R_P = 0      # 6 rows p1..p6
R_X = 6      # 3 rows x0..x2
R_S = 9      # 18 rows s_ij, i-major (s00, s01, s02, s10, ...)
R_J = 27     # J1, J2
C_Q = 29     # 6 rows q1..q6: p_bar after the DC eq. 28 filter
C_LO = 35    # lowest and highest control over the samples (u_lo, u_hi)
C_HI = 36
C_G = 37     # 14 rows g1, g2, g3 (6), g4 (6)
C_V = 51     # the violation
C_ROWS = 52
SIMD_BUFFER = C_ROWS * CHUNK


@njit(**JIT)
def window_objectives_chunk(B, nc, n, x_start, u_win, x_meas, wq, dt):
    """J1, J2 (rows R_J..; DC eqs. 3-12) of the nc (<= CHUNK) candidates whose p_bar fill rows
    R_P.. of the chunk B.

    The loop body is :func:`evaluate_window`'s, operation for operation, with every state
    and sensitivity a row of B and the candidates as the inner loop: the rows sit at constant
    offsets in one array, so the compiler vectorises the loop (a dependence distance of CHUNK at most),
    and what is common to the window (u, the measured state, the weight) is loaded once per
    step for all candidates."""
    for l in range(nc):
        B[(R_X + 0) * CHUNK + l] = x_start[0]
        B[(R_X + 1) * CHUNK + l] = x_start[1]
        B[(R_X + 2) * CHUNK + l] = x_start[2]
        for q in range(18):
            B[(R_S + q) * CHUNK + l] = 0.0
        B[R_J * CHUNK + l] = 0.0
        B[(R_J + 1) * CHUNK + l] = 0.0
    for k in range(n):
        u = u_win[k]
        m0 = x_meas[k, 0]
        m1 = x_meas[k, 1]
        m2 = x_meas[k, 2]
        w = wq[k + 1]
        for l in range(nc):
            p1 = B[0 * CHUNK + l]; p2 = B[1 * CHUNK + l]; p3 = B[2 * CHUNK + l]
            p4 = B[3 * CHUNK + l]; p5 = B[4 * CHUNK + l]; p6 = B[5 * CHUNK + l]
            x0 = B[6 * CHUNK + l]; x1 = B[7 * CHUNK + l]; x2 = B[8 * CHUNK + l]
            s00 = B[9 * CHUNK + l]; s01 = B[10 * CHUNK + l]; s02 = B[11 * CHUNK + l]
            s10 = B[12 * CHUNK + l]; s11 = B[13 * CHUNK + l]; s12 = B[14 * CHUNK + l]
            s20 = B[15 * CHUNK + l]; s21 = B[16 * CHUNK + l]; s22 = B[17 * CHUNK + l]
            s30 = B[18 * CHUNK + l]; s31 = B[19 * CHUNK + l]; s32 = B[20 * CHUNK + l]
            s40 = B[21 * CHUNK + l]; s41 = B[22 * CHUNK + l]; s42 = B[23 * CHUNK + l]
            s50 = B[24 * CHUNK + l]; s51 = B[25 * CHUNK + l]; s52 = B[26 * CHUNK + l]
            nx0 = x0 + dt * x1
            nx1 = x1 + dt * (-p1 * x1 + p2 * x2 - p6)
            nx2 = x2 + dt * (-p3 * x1 - p4 * x2 + p5 * u)
            d00 = s01
            d01 = -p1 * s01 + p2 * s02 - x1
            d02 = -p3 * s01 - p4 * s02
            d10 = s11
            d11 = -p1 * s11 + p2 * s12 + x2
            d12 = -p3 * s11 - p4 * s12
            d20 = s21
            d21 = -p1 * s21 + p2 * s22
            d22 = -p3 * s21 - p4 * s22 - x1
            d30 = s31
            d31 = -p1 * s31 + p2 * s32
            d32 = -p3 * s31 - p4 * s32 - x2
            d40 = s41
            d41 = -p1 * s41 + p2 * s42
            d42 = -p3 * s41 - p4 * s42 + u
            d50 = s51
            d51 = -p1 * s51 + p2 * s52 - 1.0
            d52 = -p3 * s51 - p4 * s52
            s00 = s00 + dt * d00; s01 = s01 + dt * d01; s02 = s02 + dt * d02
            s10 = s10 + dt * d10; s11 = s11 + dt * d11; s12 = s12 + dt * d12
            s20 = s20 + dt * d20; s21 = s21 + dt * d21; s22 = s22 + dt * d22
            s30 = s30 + dt * d30; s31 = s31 + dt * d31; s32 = s32 + dt * d32
            s40 = s40 + dt * d40; s41 = s41 + dt * d41; s42 = s42 + dt * d42
            s50 = s50 + dt * d50; s51 = s51 + dt * d51; s52 = s52 + dt * d52
            e0 = m0 - nx0
            e1 = m1 - nx1
            e2 = m2 - nx2
            J1 = B[27 * CHUNK + l] + w * (e0 * e0 + e1 * e1 + e2 * e2)
            g0 = -2.0 * (s00 * e0 + s01 * e1 + s02 * e2)
            g1 = -2.0 * (s10 * e0 + s11 * e1 + s12 * e2)
            g2 = -2.0 * (s20 * e0 + s21 * e1 + s22 * e2)
            g3 = -2.0 * (s30 * e0 + s31 * e1 + s32 * e2)
            g4 = -2.0 * (s40 * e0 + s41 * e1 + s42 * e2)
            g5 = -2.0 * (s50 * e0 + s51 * e1 + s52 * e2)
            J2 = B[28 * CHUNK + l] + w * (g0 * g0 + g1 * g1 + g2 * g2 + g3 * g3 + g4 * g4 + g5 * g5)
            B[6 * CHUNK + l] = nx0; B[7 * CHUNK + l] = nx1; B[8 * CHUNK + l] = nx2
            B[9 * CHUNK + l] = s00; B[10 * CHUNK + l] = s01; B[11 * CHUNK + l] = s02
            B[12 * CHUNK + l] = s10; B[13 * CHUNK + l] = s11; B[14 * CHUNK + l] = s12
            B[15 * CHUNK + l] = s20; B[16 * CHUNK + l] = s21; B[17 * CHUNK + l] = s22
            B[18 * CHUNK + l] = s30; B[19 * CHUNK + l] = s31; B[20 * CHUNK + l] = s32
            B[21 * CHUNK + l] = s40; B[22 * CHUNK + l] = s41; B[23 * CHUNK + l] = s42
            B[24 * CHUNK + l] = s50; B[25 * CHUNK + l] = s51; B[26 * CHUNK + l] = s52
            B[27 * CHUNK + l] = J1; B[28 * CHUNK + l] = J2

@njit(**JIT)
def window_constraints_chunk(B, nc, xc, x2_prev, p_true_c, p_prev, use_pprev, alpha, kp, kd, w_ref, sign, acc_mode,
                             dt, lower, upper, u_min, u_max, viol_measure, scale, u_over_window, xw, x2pw, ptw):
    """G (rows C_G..) and the violation (row C_V) of the nc (<= CHUNK) candidates of the chunk
    B whose p_bar and J1/J2 are in rows R_P.. and R_J..; the other arguments are
    :func:`evaluate_window`'s.

    Each candidate gets the candidate loop's operations in its order (control_u's expression, the
    NaN rules of control_range, the pairwise sum of the 14 magnitude terms), written as selects
    instead of branches so that the loops over the chunk vectorise: what a branch skips in the
    candidate loop is computed here and discarded, which changes no float that is kept."""
    inf = np.inf
    pp0 = p_prev[0]; pp1 = p_prev[1]; pp2 = p_prev[2]; pp3 = p_prev[3]; pp4 = p_prev[4]; pp5 = p_prev[5]
    for la in range(nc):
        a1 = B[(R_P + 0) * CHUNK + la]; a2 = B[(R_P + 1) * CHUNK + la]; a3 = B[(R_P + 2) * CHUNK + la]
        a4 = B[(R_P + 3) * CHUNK + la]; a5 = B[(R_P + 4) * CHUNK + la]; a6 = B[(R_P + 5) * CHUNK + la]
        if use_pprev:
            a1 = eq28_filter(alpha, a1, pp0)
            a2 = eq28_filter(alpha, a2, pp1)
            a3 = eq28_filter(alpha, a3, pp2)
            a4 = eq28_filter(alpha, a4, pp3)
            a5 = eq28_filter(alpha, a5, pp4)
            a6 = eq28_filter(alpha, a6, pp5)
        B[(C_Q + 0) * CHUNK + la] = a1; B[(C_Q + 1) * CHUNK + la] = a2; B[(C_Q + 2) * CHUNK + la] = a3
        B[(C_Q + 3) * CHUNK + la] = a4; B[(C_Q + 4) * CHUNK + la] = a5; B[(C_Q + 5) * CHUNK + la] = a6
    xs1 = xc[1]
    xs2 = xc[2]
    model = acc_mode == ACC_MODEL
    acc_c = 0.0
    if not model:
        acc_c = window_acceleration(acc_mode, xs1, xs2, x2_prev, p_true_c, dt)
    for lb in range(nc):
        b1 = B[(C_Q + 0) * CHUNK + lb]; b2 = B[(C_Q + 1) * CHUNK + lb]; b3 = B[(C_Q + 2) * CHUNK + lb]
        b4 = B[(C_Q + 3) * CHUNK + lb]; b5 = B[(C_Q + 4) * CHUNK + lb]; b6 = B[(C_Q + 5) * CHUNK + lb]
        acc_b = -b1 * xs1 + b2 * xs2 - b6 if model else acc_c
        u_b = control_with(b1, b2, b3, b4, b5, b6, xs1, xs2, acc_b, kp, kd, w_ref, sign)
        B[C_LO * CHUNK + lb] = u_b
        B[C_HI * CHUNK + lb] = u_b
    if u_over_window:
        for jw in range(xw.shape[0]):
            ws1 = xw[jw, 1]
            ws2 = xw[jw, 2]
            acc_w = 0.0
            if not model:
                acc_w = window_acceleration(acc_mode, ws1, ws2, x2pw[jw], ptw[jw], dt)
            for lc in range(nc):
                c1 = B[(C_Q + 0) * CHUNK + lc]; c2 = B[(C_Q + 1) * CHUNK + lc]
                c3 = B[(C_Q + 2) * CHUNK + lc]; c4 = B[(C_Q + 3) * CHUNK + lc]
                c5 = B[(C_Q + 4) * CHUNK + lc]; c6 = B[(C_Q + 5) * CHUNK + lc]
                acc_cl = -c1 * ws1 + c2 * ws2 - c6 if model else acc_w
                u_c = control_with(c1, c2, c3, c4, c5, c6, ws1, ws2, acc_cl, kp, kd, w_ref, sign)
                lo_c = B[C_LO * CHUNK + lc]
                hi_c = B[C_HI * CHUNK + lc]
                # the candidate loop's rule: a non-finite sample control makes both NaN, else
                # np.minimum / np.maximum, which keep a NaN already there
                finite_c = abs(u_c) < inf
                keep_lo = (lo_c != lo_c) | (lo_c < u_c)
                keep_hi = (hi_c != hi_c) | (hi_c > u_c)
                B[C_LO * CHUNK + lc] = (lo_c if keep_lo else u_c) if finite_c else np.nan
                B[C_HI * CHUNK + lc] = (hi_c if keep_hi else u_c) if finite_c else np.nan
    s0 = scale[0]; s1 = scale[1]; s2 = scale[2]; s3 = scale[3]; s4 = scale[4]; s5 = scale[5]; s6 = scale[6]
    s7 = scale[7]; s8 = scale[8]; s9 = scale[9]; s10 = scale[10]; s11 = scale[11]; s12 = scale[12]
    s13 = scale[13]
    lo0 = lower[0]; lo1 = lower[1]; lo2 = lower[2]; lo3 = lower[3]; lo4 = lower[4]; lo5 = lower[5]
    up0 = upper[0]; up1 = upper[1]; up2 = upper[2]; up3 = upper[3]; up4 = upper[4]; up5 = upper[5]
    count = viol_measure == VM_COUNT
    for l in range(nc):
        p1 = B[(R_P + 0) * CHUNK + l]; p2 = B[(R_P + 1) * CHUNK + l]; p3 = B[(R_P + 2) * CHUNK + l]
        p4 = B[(R_P + 3) * CHUNK + l]; p5 = B[(R_P + 4) * CHUNK + l]; p6 = B[(R_P + 5) * CHUNK + l]
        g0 = B[C_HI * CHUNK + l] - u_max
        g1 = u_min - B[C_LO * CHUNK + l]
        g2 = p1 - up0; g3 = p2 - up1; g4 = p3 - up2; g5 = p4 - up3; g6 = p5 - up4; g7 = p6 - up5
        g8 = lo0 - p1; g9 = lo1 - p2; g10 = lo2 - p3; g11 = lo3 - p4; g12 = lo4 - p5; g13 = lo5 - p6
        B[(C_G + 0) * CHUNK + l] = g0; B[(C_G + 1) * CHUNK + l] = g1
        B[(C_G + 2) * CHUNK + l] = g2; B[(C_G + 3) * CHUNK + l] = g3; B[(C_G + 4) * CHUNK + l] = g4
        B[(C_G + 5) * CHUNK + l] = g5; B[(C_G + 6) * CHUNK + l] = g6; B[(C_G + 7) * CHUNK + l] = g7
        B[(C_G + 8) * CHUNK + l] = g8; B[(C_G + 9) * CHUNK + l] = g9; B[(C_G + 10) * CHUNK + l] = g10
        B[(C_G + 11) * CHUNK + l] = g11; B[(C_G + 12) * CHUNK + l] = g12; B[(C_G + 13) * CHUNK + l] = g13
        # core.problem.violation: a non-finite J or G is maximally infeasible
        ok = (abs(B[R_J * CHUNK + l]) < inf) & (abs(B[(R_J + 1) * CHUNK + l]) < inf)
        ok = ok & (abs(g0) < inf) & (abs(g1) < inf) & (abs(g2) < inf) & (abs(g3) < inf) & (abs(g4) < inf)
        ok = ok & (abs(g5) < inf) & (abs(g6) < inf) & (abs(g7) < inf) & (abs(g8) < inf) & (abs(g9) < inf)
        ok = ok & (abs(g10) < inf) & (abs(g11) < inf) & (abs(g12) < inf) & (abs(g13) < inf)
        if count:
            # small integers: the order of the additions cannot change the sum
            any3 = (g2 > 0.0) | (g3 > 0.0) | (g4 > 0.0) | (g5 > 0.0) | (g6 > 0.0) | (g7 > 0.0)
            any4 = (g8 > 0.0) | (g9 > 0.0) | (g10 > 0.0) | (g11 > 0.0) | (g12 > 0.0) | (g13 > 0.0)
            v = ((1.0 if g0 > 0.0 else 0.0) + (1.0 if g1 > 0.0 else 0.0)) + ((1.0 if any3 else 0.0)
                                                                         + (1.0 if any4 else 0.0))
            B[C_V * CHUNK + l] = v if ok else 4.0
        else:
            # numpy's pairwise sum of the 14 terms, as in the candidate loop
            t0 = max(g0, 0.0) / s0; t1 = max(g1, 0.0) / s1; t2 = max(g2, 0.0) / s2; t3 = max(g3, 0.0) / s3
            t4 = max(g4, 0.0) / s4; t5 = max(g5, 0.0) / s5; t6 = max(g6, 0.0) / s6; t7 = max(g7, 0.0) / s7
            t8 = max(g8, 0.0) / s8; t9 = max(g9, 0.0) / s9; t10 = max(g10, 0.0) / s10
            t11 = max(g11, 0.0) / s11; t12 = max(g12, 0.0) / s12; t13 = max(g13, 0.0) / s13
            v = ((t0 + t1) + (t2 + t3)) + ((t4 + t5) + (t6 + t7))
            v += t8
            v += t9
            v += t10
            v += t11
            v += t12
            v += t13
            B[C_V * CHUNK + l] = v if ok else inf


@njit(**JIT)
def evaluate_window_simd(B, P, n_rows, x_start, u_win, x_meas, wq, dt, xc, x2_prev, p_true_c, p_prev,
                         use_pprev, alpha, kp, kd, w_ref, sign, acc_mode, lower, upper, u_min, u_max,
                         viol_measure, scale, u_over_window, xw, x2pw, ptw, J, G, viol, feas):
    """:func:`evaluate_window` (the same arguments after B, the same outputs) in the buffer B (SIMD_BUFFER,),
    CHUNK candidates at a time: J1/J2 by :func:`window_objectives_chunk`, then G and the
    violation by :func:`window_constraints_chunk`. G (>= n_rows, N_CON or 0): with no columns it is
    not written (:data:`G_KEPT`)."""
    n = u_win.shape[0]
    for c0 in range(0, n_rows, CHUNK):
        nc = min(CHUNK, n_rows - c0)
        for i in range(nc):
            for j in range(6):
                B[(R_P + j) * CHUNK + i] = P[c0 + i, j]
        window_objectives_chunk(B, nc, n, x_start, u_win, x_meas, wq, dt)
        window_constraints_chunk(B, nc, xc, x2_prev, p_true_c, p_prev, use_pprev, alpha, kp, kd, w_ref, sign,
                                 acc_mode, dt, lower, upper, u_min, u_max, viol_measure, scale, u_over_window,
                                 xw, x2pw, ptw)
        for i in range(nc):
            r = c0 + i
            J[r, 0] = B[R_J * CHUNK + i]
            J[r, 1] = B[(R_J + 1) * CHUNK + i]
            v = B[C_V * CHUNK + i]
            viol[r] = v
            feas[r] = v == 0.0
        if G.shape[1] > 0:  # whole runs pass G without columns (G_KEPT): they use viol and feas only
            for c in range(N_CON):
                for i in range(nc):
                    G[c0 + i, c] = B[(C_G + c) * CHUNK + i]


@njit(**JIT)
def evaluate_window(P, n_rows, x_start, u_win, x_meas, wq, dt, xc, x2_prev, p_true_c, p_prev, use_pprev,
                    alpha, kp, kd, w_ref, sign, acc_mode, lower, upper, u_min, u_max, viol_measure, scale,
                    u_over_window, xw, x2pw, ptw, J, G, viol, feas):
    """Objectives, constraints and violation of the first ``n_rows`` rows of ``P``.

    P: (>= n_rows, 6) candidates p_bar. Window data (Definition 2): x_start (3,) measured state at
    t_m, u_win (n,) recorded inputs, x_meas (n, 3) measured states t_m+dt..t_n, wq (n+1,) quadrature
    weights. Control context of g1/g2 (DC eq. 2): xc (3,) state u(t+dt) is computed from, x2_prev
    previous measured speed, p_true_c (6,) true p (acceleration "plant"), p_prev (6,) filter state
    (used when ``use_pprev``), alpha. scale (14,) magnitude divisors.
    u_over_window (``window.constraint_u_over == "window"``): g1/g2 also hold at every window
    sample, xw (m, 3) measured states, x2pw (m,) the speed one sample before each, ptw (m, 6) true
    p (``dc_window.control_range``); otherwise these are ignored (pass (0, .) arrays).
    Outputs (written in place): J (>= n_rows, 2) = [J1, J2] (DC eq. 3), G (>= n_rows, 14) = [g1, g2,
    g3 (6), g4 (6)] (DC eqs. 15-18), viol (>= n_rows,), feas (>= n_rows,) bool.

    The arithmetic copies the reference expression by expression (so G and the states are bit
    identical); only the sums over time steps in J1/J2 are accumulated sequentially, where the
    reference's einsum uses its own SIMD order: J1/J2 agree to ~1e-15 relative, not bit for bit.
    The k = 0 sample is skipped: e_bar(t_m) = 0 and s(t_m) = 0, so its term is exactly zero.

    Candidate by candidate: the Exp 4 window problem's entry (``dc_window``, engine "numba"), and
    the twin that :func:`evaluate_window_simd`, the whole run's, is tested against bit for bit
    (tests/kernels/test_dc_simd.py).
    """
    n = u_win.shape[0]
    t = np.empty(N_CON)  # magnitude terms, reused across rows
    for r in range(n_rows):
        p1 = P[r, 0]
        p2 = P[r, 1]
        p3 = P[r, 2]
        p4 = P[r, 3]
        p5 = P[r, 4]
        p6 = P[r, 5]
        # estimated model x_bar and sensitivities s^i_j (DC eqs. 7-12), zero initial conditions
        x0 = x_start[0]
        x1 = x_start[1]
        x2 = x_start[2]
        s00 = s01 = s02 = s10 = s11 = s12 = s20 = s21 = s22 = 0.0
        s30 = s31 = s32 = s40 = s41 = s42 = s50 = s51 = s52 = 0.0
        J1 = 0.0
        J2 = 0.0
        for k in range(n):
            u = u_win[k]
            nx0 = x0 + dt * x1
            nx1 = x1 + dt * (-p1 * x1 + p2 * x2 - p6)
            nx2 = x2 + dt * (-p3 * x1 - p4 * x2 + p5 * u)
            # ds = A s + df/dp; the extra df/dp terms are added after, as the reference does
            d00 = s01
            d01 = -p1 * s01 + p2 * s02 - x1        # DC eq. 7
            d02 = -p3 * s01 - p4 * s02
            d10 = s11
            d11 = -p1 * s11 + p2 * s12 + x2        # DC eq. 8
            d12 = -p3 * s11 - p4 * s12
            d20 = s21
            d21 = -p1 * s21 + p2 * s22
            d22 = -p3 * s21 - p4 * s22 - x1        # DC eq. 9
            d30 = s31
            d31 = -p1 * s31 + p2 * s32
            d32 = -p3 * s31 - p4 * s32 - x2        # DC eq. 10
            d40 = s41
            d41 = -p1 * s41 + p2 * s42
            d42 = -p3 * s41 - p4 * s42 + u         # DC eq. 11
            d50 = s51
            d51 = -p1 * s51 + p2 * s52 - 1.0       # DC eq. 12
            d52 = -p3 * s51 - p4 * s52
            s00 = s00 + dt * d00
            s01 = s01 + dt * d01
            s02 = s02 + dt * d02
            s10 = s10 + dt * d10
            s11 = s11 + dt * d11
            s12 = s12 + dt * d12
            s20 = s20 + dt * d20
            s21 = s21 + dt * d21
            s22 = s22 + dt * d22
            s30 = s30 + dt * d30
            s31 = s31 + dt * d31
            s32 = s32 + dt * d32
            s40 = s40 + dt * d40
            s41 = s41 + dt * d41
            s42 = s42 + dt * d42
            s50 = s50 + dt * d50
            s51 = s51 + dt * d51
            s52 = s52 + dt * d52
            x0 = nx0
            x1 = nx1
            x2 = nx2
            e0 = x_meas[k, 0] - x0
            e1 = x_meas[k, 1] - x1
            e2 = x_meas[k, 2] - x2
            w = wq[k + 1]
            J1 += w * (e0 * e0 + e1 * e1 + e2 * e2)
            g0 = -2.0 * (s00 * e0 + s01 * e1 + s02 * e2)   # DC eq. 4
            g1 = -2.0 * (s10 * e0 + s11 * e1 + s12 * e2)
            g2 = -2.0 * (s20 * e0 + s21 * e1 + s22 * e2)
            g3 = -2.0 * (s30 * e0 + s31 * e1 + s32 * e2)
            g4 = -2.0 * (s40 * e0 + s41 * e1 + s42 * e2)
            g5 = -2.0 * (s50 * e0 + s51 * e1 + s52 * e2)
            J2 += w * (g0 * g0 + g1 * g1 + g2 * g2 + g3 * g3 + g4 * g4 + g5 * g5)
        J[r, 0] = J1
        J[r, 1] = J2
        # g1/g2: the control this candidate would produce (DC eq. 2), after the DC eq. 28 filter
        if use_pprev:
            q1 = eq28_filter(alpha, p1, p_prev[0])
            q2 = eq28_filter(alpha, p2, p_prev[1])
            q3 = eq28_filter(alpha, p3, p_prev[2])
            q4 = eq28_filter(alpha, p4, p_prev[3])
            q5 = eq28_filter(alpha, p5, p_prev[4])
            q6 = eq28_filter(alpha, p6, p_prev[5])
        else:
            q1, q2, q3, q4, q5, q6 = p1, p2, p3, p4, p5, p6
        uc = control_u(q1, q2, q3, q4, q5, q6, xc[1], xc[2], x2_prev, p_true_c, acc_mode, dt, kp, kd, w_ref,
                       sign)
        u_lo = uc
        u_hi = uc
        if u_over_window:
            # control_range: np.minimum/np.maximum (NaN-propagating) over the samples, and a
            # non-finite sample control makes both NaN
            for jw in range(xw.shape[0]):
                uj = control_u(q1, q2, q3, q4, q5, q6, xw[jw, 1], xw[jw, 2], x2pw[jw], ptw[jw], acc_mode, dt,
                               kp, kd, w_ref, sign)
                if np.isfinite(uj):
                    if not (np.isnan(u_lo) or u_lo < uj):
                        u_lo = uj
                    if not (np.isnan(u_hi) or u_hi > uj):
                        u_hi = uj
                else:
                    u_lo = np.nan
                    u_hi = np.nan
        G[r, 0] = u_hi - u_max
        G[r, 1] = u_min - u_lo
        for j in range(D):
            G[r, 2 + j] = P[r, j] - upper[j]
            G[r, 8 + j] = lower[j] - P[r, j]
        # violation (core.problem.violation): non-finite J or G -> maximally infeasible
        bad = not (np.isfinite(J1) and np.isfinite(J[r, 1]))
        for c in range(N_CON):
            if not np.isfinite(G[r, c]):
                bad = True
        if viol_measure == VM_COUNT:
            if bad:
                v = 4.0
            else:
                v = 0.0
                if G[r, 0] > 0.0:
                    v += 1.0
                if G[r, 1] > 0.0:
                    v += 1.0
                for lo_c in (2, 8):
                    for c in range(lo_c, lo_c + 6):
                        if G[r, c] > 0.0:
                            v += 1.0
                            break
        else:
            if bad:
                v = np.inf
            else:
                # numpy's pairwise sum of 14 terms: 8 partial sums combined as a tree, then the
                # rest sequentially; copied so the magnitude is bit identical
                for c in range(N_CON):
                    t[c] = max(G[r, c], 0.0) / scale[c]
                v = ((t[0] + t[1]) + (t[2] + t[3])) + ((t[4] + t[5]) + (t[6] + t[7]))
                for c in range(8, N_CON):
                    v += t[c]
        viol[r] = v
        feas[r] = v == 0.0


# --- the whole run: one helper per function of the numpy reference ---------------------------
#
# Tuples group what the reference keeps in one object, so the helpers' signatures read like the
# reference's: W the window problem (``DCWindowProblem``: WindowData + ControlContext), pop and
# child the populations (``Population``: X, J, G, violation, feasible), de the ``DESettings``,
# online the ``OnlineSettings``.
W_LOWER, W_UPPER = 16, 17  # positions of p_MIN, p_MAX in W (evaluate_window's lower, upper)
# Columns of G a whole run keeps: none. In lockstep the constraints and the violation are computed
# in registers, and the run uses only viol and feas (the population's G was copied about, never
# read: ~10 % of an evaluation).
G_KEPT = 0


@njit(**JIT)
def window_problem(y, u, p_true, start, end, wq, dt, p_prev, use_pprev, alpha, kp, kd, w_ref, sign, acc_mode,
                   lower, upper, u_lo, u_hi, viol_measure, scale, u_over_window, B):
    """W: the window t_start..t_end as the tuple of ``evaluate_window``'s arguments, and the buffer B
    (``dc_motor.closed_loop`` building WindowData, ControlContext and DCWindowProblem).

    y (n+1, 3) measured states, u (n+1,) inputs, p_true (n+1, 6); the control context is taken at
    t_end, and with ``u_over_window`` also at the samples t_start..t_end-1 (their previous speed
    clamped at sample 0, as the reference's ``np.maximum(..., 0)``).
    """
    if u_over_window:
        xw = y[start:end]
        ptw = p_true[start:end]
        x2pw = np.empty(end - start)
        for jw in range(start, end):
            x2pw[jw - start] = y[max(jw - 1, 0), 1]
    else:
        xw = y[0:0]
        ptw = p_true[0:0]
        x2pw = np.empty(0)
    return (y[start], u[start:end], y[start + 1:end + 1], wq, dt, y[end], y[end - 1, 1], p_true[end], p_prev,
            use_pprev, alpha, kp, kd, w_ref, sign, acc_mode, lower, upper, u_lo, u_hi, viol_measure, scale,
            u_over_window, xw, x2pw, ptw, B)


@njit(inline="always", **JIT)
def evaluate_rows(W, P, n_rows, J, G, viol, feas):
    """``evaluate_population(problem, P[:n_rows])`` on the window W: :func:`evaluate_window_simd`,
    in the buffer W[26]."""
    evaluate_window_simd(W[26], P, n_rows, W[0], W[1], W[2], W[3], W[4], W[5], W[6], W[7], W[8], W[9], W[10],
                         W[11], W[12], W[13], W[14], W[15], W[16], W[17], W[18], W[19], W[20], W[21], W[22],
                         W[23], W[24], W[25], J, G, viol, feas)
