"""The multi-objective PSO of Exp 4 (``optimisers.pso``): the leader archive truncated by crowding,
the leaders of each particle (archive, global or ring topology, best by ranking) and one generation
on the window problem (constriction or inertia form).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from motorde.kernels.dc.codes import (CH_CONSTRAINED_DOMINATION, D, FORM_INERTIA, JIT, LEADER_BEST, M_CAP, M_CH,
    M_CHI, M_FORM, M_GMAX, M_LEADER, M_LPETA, M_LPW1, M_LPW2, M_PHI1, M_PHI2, M_RANKING, M_TOPO, M_VMAX, M_W0, M_W1,
    TOPO_RING)
from motorde.kernels.dc.rng import draw_double, draw_index
from motorde.kernels.dc.scalar import copy_row, dominates2, nan_last_less, np_clip
from motorde.kernels.dc.window import W_LOWER, W_UPPER, evaluate_rows
from motorde.kernels.dc.de import rank_before
from motorde.kernels.dc.selection import archive_update, rank_secondary
from motorde.kernels.dc.nsga2 import crowding_into


@njit(**JIT)
def truncate_leaders(lX, lJ, nl, cap, lcrowd, zeros, cw):
    """``pso.truncate_by_crowding``: at most cap members of the leader archive lX[:nl], lJ[:nl],
    the cap largest crowding distances kept (stable: ties to the earlier member), in archive
    order. Returns the new nl."""
    if nl <= cap:
        return nl
    crowding_into(lJ, zeros, nl, lcrowd, cw)
    w = 0
    for q in range(nl):
        pos = 0  # q's place in argsort(-crowd, kind="stable")
        for q2 in range(nl):
            if nan_last_less(-lcrowd[q2], -lcrowd[q]) or (q2 < q and not nan_last_less(-lcrowd[q], -lcrowd[q2])):
                pos += 1
        if pos < cap:
            copy_row(lX, w, lX, q)
            lJ[w, 0] = lJ[q, 0]
            lJ[w, 1] = lJ[q, 1]
            w += 1
    return w


@njit(**JIT)
def choose_leaders_into(st, lX, lJ, nl, pX, pv, NP, L, lcrowd, zeros, ab, coin, cw):
    """L (NP, 6) <- ``pso.choose_leaders``: per particle the winner of a binary tournament between
    two random leaders (larger crowding wins, then a coin), or, with no leader yet, between two
    random personal bests (smaller violation wins, then a coin). Draws a, b (integers) then the
    coins. ab (2 NP,) int64, coin (NP,) bool: scratch."""
    if nl > 0:
        crowding_into(lJ, zeros, nl, lcrowd, cw)
        for q in range(2 * NP):
            ab[q] = draw_index(st, nl)
    else:
        for q in range(2 * NP):
            ab[q] = draw_index(st, NP)
    for i in range(NP):
        coin[i] = draw_double(st) < 0.5
    for i in range(NP):
        a = ab[i]
        b = ab[NP + i]
        if nl > 0:
            win = a if (lcrowd[a] > lcrowd[b] or (lcrowd[a] == lcrowd[b] and coin[i])) else b
            copy_row(L, i, lX, win)
        else:
            win = a if (pv[a] < pv[b] or (pv[a] == pv[b] and coin[i])) else b
            copy_row(L, i, pX, win)


@njit(**JIT)
def constrained_dominates2(J, viol, feas, a, b):
    """Member a constrained-dominates b (``pso.constrained_dominates``, Deb et al. 2002 Sec. V)."""
    if feas[a] and feas[b]:
        return dominates2(J[a, 0], J[a, 1], J[b, 0], J[b, 1])
    if feas[a] or feas[b]:
        return feas[a]
    return viol[a] < viol[b]


@njit(**JIT)
def ring_leaders_into(st, pJ, pv, pf, NP, u, lidx):
    """lidx (NP,) <- ``pso.local_leaders``: one uniform per particle, then the pick-th of the
    personal bests of i-1, i, i+1 that no other of the three constrained-dominates."""
    for i in range(NP):
        u[i] = draw_double(st)
    for i in range(NP):
        nb0 = (i - 1) % NP
        nb2 = (i + 1) % NP
        m = 0
        keep0 = keep1 = keep2 = True
        for c in range(3):
            q = nb0 if c == 0 else (i if c == 1 else nb2)
            kept = True
            for o in range(3):
                r = nb0 if o == 0 else (i if o == 1 else nb2)
                if o != c and constrained_dominates2(pJ, pv, pf, r, q):
                    kept = False
            if c == 0:
                keep0 = kept
            elif c == 1:
                keep1 = kept
            else:
                keep2 = kept
            if kept:
                m += 1
        pick = np.int64(u[i] * m)
        t = 0
        for c in range(3):
            kept = keep0 if c == 0 else (keep1 if c == 1 else keep2)
            if kept:
                if t == pick:
                    lidx[i] = nb0 if c == 0 else (i if c == 1 else nb2)
                t += 1


@njit(**JIT)
def best_leaders_into(pJ, pv, pf, NP, ring, ranking, w1, w2, eta, sec, lidx):
    """lidx (NP,) <- ``pso.best_leaders``: the personal best first in the constrained order of the
    ranking (:func:`rank_secondary`, :func:`rank_before`), of the swarm or of the ring i-1, i, i+1."""
    best = rank_secondary(pJ, pv, pf, NP, ranking, w1, w2, eta, sec)
    for i in range(NP):
        if ring:
            w = (i - 1) % NP
            for q in (i, (i + 1) % NP):
                if rank_before(q, w, pf, sec):
                    w = q
            lidx[i] = w
        else:
            lidx[i] = best


@njit(**JIT)
def pso_generation(st, W, pop, swarm, leaders, nl, ws, mopt, g):
    """Generation g (0-based) of ``pso.pso_optimise`` on the window W: leaders (the topology and
    leader readings), the velocity update (constriction or inertia weight) and position update
    (velocity limit, absorbing walls), the swarm's evaluation into swarm = (X, V, J, G,
    violation, feasible), the personal-best update of pop (``better_by_feasibility`` and
    ``merge``), the leader archive (X, J) update and truncation. Returns (leaders, nl)."""
    pX, pJ, pG, pv, pf = pop
    X, V, sJ, sG, sv, sf = swarm
    lX, lJ = leaders
    NP = X.shape[0]
    L, r1, r2, lcrowd, zeros, ab, coin = ws[6]
    sec, u, lidx = ws[7]
    cw = ws[3]
    lower = W[W_LOWER]
    upper = W[W_UPPER]
    chi = mopt[M_CHI]
    phi1 = mopt[M_PHI1]
    phi2 = mopt[M_PHI2]
    v_max = mopt[M_VMAX]
    inertia = mopt[M_FORM] == FORM_INERTIA
    w = 0.0
    if inertia:
        g_max = int(mopt[M_GMAX])
        w = mopt[M_W0] if g_max == 1 else mopt[M_W0] + (mopt[M_W1] - mopt[M_W0]) * g / (g_max - 1)
    if mopt[M_LEADER] == LEADER_BEST or mopt[M_TOPO] == TOPO_RING:
        if mopt[M_LEADER] == LEADER_BEST:
            best_leaders_into(pJ, pv, pf, NP, mopt[M_TOPO] == TOPO_RING, int(mopt[M_RANKING]), mopt[M_LPW1],
                              mopt[M_LPW2], mopt[M_LPETA], sec, lidx)
        else:
            ring_leaders_into(st, pJ, pv, pf, NP, u, lidx)
        for i in range(NP):
            copy_row(L, i, pX, lidx[i])
    else:
        choose_leaders_into(st, lX, lJ, nl, pX, pv, NP, L, lcrowd, zeros, ab, coin, cw)
    for i in range(NP):
        for j in range(D):
            r1[i, j] = draw_double(st)
    for i in range(NP):
        for j in range(D):
            r2[i, j] = draw_double(st)
    for i in range(NP):
        for j in range(D):
            if inertia:
                v = w * V[i, j] + phi1 * r1[i, j] * (pX[i, j] - X[i, j]) + phi2 * r2[i, j] * (L[i, j] - X[i, j])
            else:
                v = chi * (V[i, j] + phi1 * r1[i, j] * (pX[i, j] - X[i, j]) + phi2 * r2[i, j] * (L[i, j] - X[i, j]))
            if v_max > 0:
                vlim = v_max * (upper[j] - lower[j])
                v = np_clip(v, -vlim, vlim)
            x = X[i, j] + v
            if x < lower[j] or x > upper[j]:  # absorbing walls
                v = 0.0
            X[i, j] = np_clip(x, lower[j], upper[j])
            V[i, j] = v
    evaluate_rows(W, X, NP, sJ, sG, sv, sf)
    for i in range(NP):
        coin[i] = draw_double(st) < 0.5
    for i in range(NP):
        if sf[i] and pf[i]:
            n_dom = dominates2(sJ[i, 0], sJ[i, 1], pJ[i, 0], pJ[i, 1])
            o_dom = dominates2(pJ[i, 0], pJ[i, 1], sJ[i, 0], sJ[i, 1])
            if mopt[M_CH] == CH_CONSTRAINED_DOMINATION:
                take = n_dom
            else:
                take = n_dom or ((not n_dom) and (not o_dom) and coin[i])
        elif sf[i] or pf[i]:
            take = sf[i]
        else:
            take = sv[i] < pv[i]
        if take:
            copy_row(pX, i, X, i)
            copy_row(pJ, i, sJ, i)
            copy_row(pG, i, sG, i)
            pv[i] = sv[i]
            pf[i] = sf[i]
    lX, lJ, nl = archive_update(lX, lJ, nl, X, sJ, sf, NP)
    nl = truncate_leaders(lX, lJ, nl, int(mopt[M_CAP]), lcrowd, zeros, cw)
    return (lX, lJ), nl
