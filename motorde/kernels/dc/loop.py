"""Algorithm 1, the whole DC-motor run in one compiled call (``families.dc_motor.loop.closed_loop``):
plant, measurement, window problem, ``online.solve_window``, filter (DC eq. 28) and control (DC
eq. 2), step by step. ``run_closed_loop`` runs MDE-IIP-NDSM, ``run_closed_loop_moo`` NSGA-II or
PSO (Exp 4); the config reaches them as option codes (``families.dc_motor.fast``).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from motorde.kernels.dc.codes import (CU_APPLIED, D, FILT_NONE, FINIT_ZERO, F_ALPHA, F_CR, F_DIVERGE, F_DT, F_ETA,
    F_F, F_K, F_KD, F_KP, F_SIGN, F_UINIT, F_UMAX, F_UMIN, F_W1, F_W2, F_WREF, I_ACC, I_BOUNDS, I_CAP, I_CLIPU,
    I_CONSTRAINT_U, I_CROSS, I_DIRORDER, I_FILTER, I_FINIT, I_GMAX, I_MEM, I_MUT, I_N, I_NDSCOUNT, I_NEED_ORDER,
    I_NIDX, I_NP, I_NSEEDMAX, I_NW, I_RANKING, I_REEVAL, I_RULE, I_SAMPLER, I_SEEDPREV, I_SET, I_SURVIVAL, I_TIE,
    I_TIMING, I_UOVER, I_VIOL, JIT, NDSCOUNT_START, SEEDPREV_FILTERED, SEEDPREV_RAW, SET_ARCHIVE, TIMING_CURRENT,
    UOVER_WINDOW)
from motorde.kernels.dc.control import control_u, eq28_filter, filter_state, plant_step
from motorde.kernels.dc.window import G_KEPT, SIMD_BUFFER, window_problem
from motorde.kernels.dc.online import DESettings, OnlineSettings, optimiser_workspace, solve_window


@njit(**JIT)
def run_closed_loop(st, iopt, fopt, x0, z, noise_std, p_true, lower, upper, wq, scale):
    """Algorithm 1 with MDE-IIP-NDSM for one run (``dc_motor.closed_loop``, algorithm "mde").

    st: the run's optimiser stream (STREAM_OPTIMISER) as a PCG64 state array (``rng.pcg_state``). iopt
    (N_IOPT,), fopt (N_FOPT,): option codes (see the I_* / F_* indices). x0 (3,) x(0); z (n+1, 3)
    standard normals of the noise stream, drawn by the caller in the reference's order; noise_std
    (3,); p_true (n+1, 6) true p(t_k) of Table 1; lower/upper (6,) p_MIN/p_MAX; wq (nw+1,)
    quadrature weights; scale (14,) magnitude divisors. The population is evaluated in lockstep.

    Returns x, y (n+1, 3), u (n+1,), p_applied, p_raw (n+1, 6), win (5, n - nw) rows J1, J2,
    n_front, n_feasible, chosen_feasible, front_X (m, 6), front_J (m, 2), n_eval, diverged, and
    fronts (sum of n_front, 2): every window's front (J1, J2), one after the other.
    """
    de = DESettings(G_max=iopt[I_GMAX], need_order=iopt[I_NEED_ORDER] != 0, ranking=iopt[I_RANKING],
                    n_idx=iopt[I_NIDX], mutation=iopt[I_MUT], crossover=iopt[I_CROSS], F=fopt[F_F], K=fopt[F_K],
                    CR=fopt[F_CR], bounds=iopt[I_BOUNDS], tie_rule=iopt[I_TIE], survival=iopt[I_SURVIVAL],
                    w1=fopt[F_W1], w2=fopt[F_W2], eta=fopt[F_ETA], sampler=iopt[I_SAMPLER],
                    dir_order=iopt[I_DIRORDER])
    return closed_loop(st, iopt, fopt, x0, z, noise_std, p_true, lower, upper, wq, scale, de)


@njit(**JIT)
def run_closed_loop_moo(st, iopt, fopt, mopt, x0, z, noise_std, p_true, lower, upper, wq, scale):
    """Algorithm 1 with NSGA-II or PSO (mopt[M_ALGO]) for one run (``dc_motor.closed_loop``,
    algorithms "nsga2" and "pso", Exp 4): the whole on-line loop in one call.

    st: the run's optimiser stream as a PCG64 state array (``pcg_state``); mopt (N_MOPT,): the
    algorithm's settings (``families.dc_motor.fast.encode_moo_options``). The other arguments and the
    returned tuple are :func:`run_closed_loop`'s (the DE slots of iopt/fopt are unused).
    """
    return closed_loop(st, iopt, fopt, x0, z, noise_std, p_true, lower, upper, wq, scale, mopt)


@njit(**JIT)
def closed_loop(rng, iopt, fopt, x0, z, noise_std, p_true, lower, upper, wq, scale, opt):
    """The loop of Algorithm 1 behind :func:`run_closed_loop` (opt: the ``online.DESettings``) and
    :func:`run_closed_loop_moo` (opt: mopt): plant, measurement, window problem,
    :func:`solve_window`, filter (DC eq. 28) and control (DC eq. 2), step by step."""
    NP = iopt[I_NP]
    nw = iopt[I_NW]
    n = iopt[I_N]
    timing_current = iopt[I_TIMING] == TIMING_CURRENT
    acc_mode = iopt[I_ACC]
    clip_u = iopt[I_CLIPU] != 0
    constraint_applied = iopt[I_CONSTRAINT_U] == CU_APPLIED
    viol_measure = iopt[I_VIOL]
    memory_on = iopt[I_MEM] != 0
    seed_prev = iopt[I_SEEDPREV]
    no_previous = np.empty(0)
    fkind = iopt[I_FILTER]
    filter_started = iopt[I_FINIT] == FINIT_ZERO
    u_over_window = iopt[I_UOVER] == UOVER_WINDOW
    dt = fopt[F_DT]
    u_init = fopt[F_UINIT]
    kp = fopt[F_KP]
    kd = fopt[F_KD]
    w_ref = fopt[F_WREF]
    sign = fopt[F_SIGN]
    u_lo = fopt[F_UMIN]
    u_hi = fopt[F_UMAX]
    w1 = fopt[F_W1]
    w2 = fopt[F_W2]
    eta = fopt[F_ETA]
    alpha = fopt[F_ALPHA]
    diverge_abs = fopt[F_DIVERGE]
    online = OnlineSettings(NP=NP, memory=memory_on, reevaluate=iopt[I_REEVAL] != 0, n_seed_max=iopt[I_NSEEDMAX],
                            rule=iopt[I_RULE], set_archive=iopt[I_SET] == SET_ARCHIVE, w1=w1, w2=w2, eta=eta,
                            cap=iopt[I_CAP])
    nds_at_start = iopt[I_NDSCOUNT] == NDSCOUNT_START

    x = np.full((n + 1, 3), np.nan)
    y = np.full((n + 1, 3), np.nan)
    u = np.full(n + 1, np.nan)
    p_applied = np.zeros((n + 1, 6))
    p_raw = np.zeros((n + 1, 6))
    n_win = max(n - nw, 0)
    win = np.full((5, n_win), np.nan)
    x[0] = x0
    y[0] = x[0] + noise_std * z[0]
    u[0] = u_init

    # population and the optimiser's scratch buffers, allocated once per run
    B = np.empty(SIMD_BUFFER)
    pop = (np.empty((NP, D)), np.empty((NP, 2)), np.empty((NP, G_KEPT)), np.empty(NP), np.empty(NP, np.bool_))
    ws = optimiser_workspace(NP, opt, G_KEPT)
    span = upper - lower
    aX = np.empty((4 * NP, D))
    aJ = np.empty((4 * NP, 2))
    # typed int64/bool from the start: a literal 0 / False here would make numba compile
    # solve_window and everything below it twice, once for the literal and once for the variable
    na = np.int64(0)
    have_memory = np.bool_(False)   # the reference's ``memory is not None``
    front_X = np.empty((0, D))
    front_J = np.empty((0, 2))
    # every window's front, back to back; 4 NP rows per window is a first guess (grown below)
    fronts = np.empty((n_win * 4 * NP, 2))
    nf = 0
    n_eval = 0
    diverged = False
    p_prev = np.zeros(6)

    for k in range(n):
        u_plant = u[k]
        if clip_u:
            u_plant = min(max(u_plant, u_lo), u_hi)
        plant_step(x, k, u_plant, p_true[k], dt)
        for j in range(3):
            y[k + 1, j] = x[k + 1, j] + noise_std[j] * z[k + 1, j]
        err = w_ref - x[k + 1, 1]
        finite = np.isfinite(x[k + 1, 0]) and np.isfinite(x[k + 1, 1]) and np.isfinite(x[k + 1, 2])
        if not (finite and abs(err) <= diverge_abs):
            diverged = True
            break
        if k < nw:
            u[k + 1] = u_init
            continue
        end = k + 1 if timing_current else k
        start = end - nw
        prev_applied = p_applied[k]
        prev_raw = p_raw[k]
        use_filter = fkind != FILT_NONE and filter_started
        if use_filter:
            filter_state(fkind, prev_applied, prev_raw, p_prev)
        W = window_problem(y, u, p_true, start, end, wq, dt, p_prev, use_filter and constraint_applied, alpha, kp,
                           kd, w_ref, sign, acc_mode, lower, upper, u_lo, u_hi, viol_measure, scale,
                           u_over_window, B)
        if seed_prev == SEEDPREV_FILTERED:
            previous = prev_applied
        elif seed_prev == SEEDPREV_RAW:
            previous = prev_raw
        else:
            previous = no_previous
        aX, aJ, na, have_memory, chosen, cj0, cj1, c_feas, front_X, front_J, n_feas, n_eval_w, n_start = \
            solve_window(rng, W, pop, ws, aX, aJ, na, have_memory, previous, span, online, opt)
        n_eval += n_eval_w

        iw = k - nw
        win[0, iw] = cj0
        win[1, iw] = cj1
        win[2, iw] = n_start if nds_at_start else front_X.shape[0]
        m = front_J.shape[0]
        if nf + m > fronts.shape[0]:
            # the memory is unbounded without a cap, so a front can outgrow the 4 NP guess:
            # grow geometrically (amortised O(1) per row) rather than fail
            grown = np.empty((max(2 * fronts.shape[0], nf + m), 2))
            grown[:nf] = fronts[:nf]
            fronts = grown
        fronts[nf:nf + m] = front_J
        nf += m
        win[3, iw] = n_feas
        win[4, iw] = 1.0 if c_feas else 0.0
        p_raw[k + 1] = chosen
        if use_filter:
            for j in range(6):
                p_applied[k + 1, j] = eq28_filter(alpha, chosen[j], p_prev[j])
        else:
            p_applied[k + 1] = chosen
        filter_started = True

        # the control actually applied, DC eq. 2 with p_applied
        pa = p_applied[k + 1]
        yc = y[end]
        u[k + 1] = control_u(pa[0], pa[1], pa[2], pa[3], pa[4], pa[5], yc[1], yc[2], y[end - 1, 1], p_true[end],
                             acc_mode, dt, kp, kd, w_ref, sign)
        if not np.isfinite(u[k + 1]):
            diverged = True
            break
    return x, y, u, p_applied, p_raw, win, front_X, front_J, n_eval, diverged, fronts[:nf].copy()
