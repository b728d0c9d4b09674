"""The compiled window evaluation of the generic on-line family, built around the user's functions.

:func:`make_window_evaluator` takes a plant's one-candidate numba functions ``rhs(t, x, u, p,
out)``, ``jac_x(...)``, ``jac_p(...)`` and a controller's ``law(t, x, r, p, g) -> float`` and
returns a compiled ``evaluate_window`` that loops over the candidates: the Euler model and its
sensitivities (s' = A s + B), J1 and J2 (DC eqs. 3-4) with the quadrature weights, the control
the candidate would apply next (after the DC eq. 28 filter) and the constraints g1-g4 (DC eqs.
15-18). The numpy reference is ``problems.online_window.OnlineWindowProblem.evaluate``; the two
agree up to the order of the sums (tests/problems/test_online_window.py).

The user's functions are compile-time constants of the closure, so numba inlines the calls;
nothing is cached on disk (a closure has no stable file to key the cache on): each process
compiles once per plant and controller.
"""
from __future__ import annotations

import numpy as np
from numba import njit


def make_window_evaluator(rhs, jac_x, jac_p, law, n_x: int, n_p: int):
    """The compiled ``evaluate_window(P, t0, x_start, u, x_meas, dt, w, t_c, x_c, r, p_prev,
    has_prev, alpha, g, lower, upper, u_min, u_max, J, G)`` for one plant and controller; it
    fills J (N, 2) and G (N, 2 + 2 n_p)."""

    @njit(cache=False, error_model="numpy")  # a wild candidate gives inf / nan (infeasible), never an exception
    def evaluate_window(P, t0, x_start, u, x_meas, dt, w, t_c, x_c, r, p_prev, has_prev, alpha, g,
                        lower, upper, u_min, u_max, J, G):
        N = P.shape[0]
        n = u.shape[0]
        xb = np.empty(n_x)
        S = np.empty((n_p, n_x))
        Sn = np.empty((n_p, n_x))
        f = np.empty(n_x)
        A = np.empty((n_x, n_x))
        B = np.empty((n_x, n_p))
        pa = np.empty(n_p)
        for c in range(N):
            p = P[c]
            for j in range(n_x):
                xb[j] = x_start[j]
            S[:, :] = 0.0
            j1 = 0.0
            j2 = 0.0
            for k in range(n):
                t = t0 + k * dt
                rhs(t, xb, u[k], p, f)
                jac_x(t, xb, u[k], p, A)
                jac_p(t, xb, u[k], p, B)
                for i in range(n_p):
                    for j in range(n_x):
                        acc = B[j, i]
                        for m in range(n_x):
                            acc += A[j, m] * S[i, m]
                        Sn[i, j] = S[i, j] + dt * acc
                for j in range(n_x):
                    xb[j] = xb[j] + dt * f[j]
                S[:, :] = Sn
                ee = 0.0
                for j in range(n_x):
                    e = x_meas[k, j] - xb[j]
                    ee += e * e
                gg = 0.0
                for i in range(n_p):
                    gi = 0.0
                    for j in range(n_x):
                        gi += S[i, j] * (x_meas[k, j] - xb[j])
                    gi *= -2.0
                    gg += gi * gi
                j1 += w[k + 1] * ee  # sample 0 has e = 0: the window starts at the measured state
                j2 += w[k + 1] * gg
            J[c, 0] = j1
            J[c, 1] = j2
            for i in range(n_p):
                pa[i] = alpha * p[i] + (1.0 - alpha) * p_prev[i] if has_prev else p[i]
            uc = law(t_c, x_c, r, pa, g)
            G[c, 0] = uc - u_max
            G[c, 1] = u_min - uc
            for i in range(n_p):
                G[c, 2 + i] = p[i] - upper[i]
                G[c, 2 + n_p + i] = lower[i] - p[i]

    return evaluate_window
