"""Ranking, decision (DC eq. 27), Algorithm 2's selection and the external memory (Algorithm 1
line 25), as ``optimisers.decision``, ``selection``, ``archive`` and ``pareto`` compute them.
"""
from __future__ import annotations

import numpy as np
from numba import njit

from motorde.kernels.dc.codes import JIT, RANK_J1, RULE_MIN_J1, SURV_PARETO, TIE_COIN, TIE_PARENT
from motorde.kernels.dc.rng import draw_double
from motorde.kernels.dc.scalar import copy_row, dominates2, nan_last_less, np_scalar_power
from motorde.kernels.dc.de import rank_before


# --- ranking, decision ------------------------------------------------------------------

@njit(**JIT)
def lp_distance(J, idx, n_idx, w1, w2, eta, jmax0, jmax1, out):
    """DC eq. 27 with J* = 0 for rows ``idx[:n_idx]`` of J (N, 2): out[t] = L_p of J[idx[t]].

    An objective with zero range (J_max - J* = 0) contributes 0, as in the reference; the powers
    are ``np_scalar_power`` (``core.portable.power`` in the reference).
    """
    inv = 1.0 / eta
    for t in range(n_idx):
        r = idx[t]
        t0 = np.abs((J[r, 0] - 0.0) / jmax0) if jmax0 > 0 else 0.0
        t1 = np.abs((J[r, 1] - 0.0) / jmax1) if jmax1 > 0 else 0.0
        out[t] = np_scalar_power(np_scalar_power(w1 * t0, eta) + np_scalar_power(w2 * t1, eta), inv)


@njit(**JIT)
def column_max(J, idx, n_idx, col):
    """max over rows idx[:n_idx] of J[:, col], NaN-propagating like ndarray.max."""
    m = J[idx[0], col]
    for t in range(1, n_idx):
        v = J[idx[t], col]
        if np.isnan(v) or v > m:
            m = v
            if np.isnan(v):
                break
    return m


@njit(**JIT)
def feasible_indices(feas, n, idx):
    """Write the indices of the feasible rows among 0..n-1 into idx[:nf], in order; -> nf."""
    nf = 0
    for i in range(n):
        if feas[i]:
            idx[nf] = i
            nf += 1
    return nf


@njit(**JIT)
def rank_secondary(J, viol, feas, n, mode, w1, w2, eta, sec):
    """sec (n,): the ``secondary`` key of ``constrained_order(pop, ranking_key(pop, mode))``.

    Feasible members: L_p normalised over the feasible members (mode lp) or J1 (mode j1);
    infeasible: the violation. Returns the index of x_best (position 0 of the order).
    """
    idx = np.empty(n, np.int64)
    nf = feasible_indices(feas, n, idx)
    for i in range(n):
        sec[i] = viol[i]
    if mode == RANK_J1:
        for t in range(nf):
            sec[idx[t]] = J[idx[t], 0]
    elif nf > 0:
        tmp = np.empty(nf)
        lp_distance(J, idx, nf, w1, w2, eta, column_max(J, idx, nf, 0), column_max(J, idx, nf, 1), tmp)
        for t in range(nf):
            sec[idx[t]] = tmp[t]
    best = 0
    for i in range(1, n):
        if rank_before(i, best, feas, sec):
            best = i
    return best


@njit(**JIT)
def choose(J, viol, feas, n, rule, w1, w2, eta):
    """Index the decision maker picks among rows 0..n-1 (``decision.choose``, nadir = same set).

    No feasible member: least violation, ties by J1, then index. Otherwise the feasible member
    with the smallest L_p (J_max over the feasible members) or J1, ties to the lower index.
    """
    idx = np.empty(n, np.int64)
    nf = feasible_indices(feas, n, idx)
    if nf == 0:
        best = 0
        for i in range(1, n):
            if nan_last_less(viol[i], viol[best]) or (
                    not nan_last_less(viol[best], viol[i]) and nan_last_less(J[i, 0], J[best, 0])):
                best = i
        return best
    key = np.empty(nf)
    if rule == RULE_MIN_J1:
        for t in range(nf):
            key[t] = J[idx[t], 0]
    else:
        lp_distance(J, idx, nf, w1, w2, eta, column_max(J, idx, nf, 0), column_max(J, idx, nf, 1), key)
    bt = 0
    for t in range(1, nf):
        if nan_last_less(key[t], key[bt]):
            bt = t
    return idx[bt]


# --- selection, archive ------------------------------------------------------------------

@njit(**JIT)
def child_survives(rng, pJ, pv, pf, cJ, cv, cf, tie_rule, survival, take):
    """take (NP,) bool: the child replaces its parent (Algorithm 2). One coin per pair is always
    drawn, in pair order, whatever the comparisons give, as in the reference."""
    n_pop = pJ.shape[0]
    for i in range(n_pop):
        # the comparisons draw nothing, so drawing pair i's coin here gives the reference's
        # stream (all NP coins first) without an array for them
        coin = draw_double(rng) <= 0.5
        if pf[i] and cf[i]:
            if survival == SURV_PARETO:
                c_dom = dominates2(cJ[i, 0], cJ[i, 1], pJ[i, 0], pJ[i, 1])
                p_dom = dominates2(pJ[i, 0], pJ[i, 1], cJ[i, 0], cJ[i, 1])
                if tie_rule == TIE_COIN:
                    tt = coin
                elif tie_rule == TIE_PARENT:
                    tt = False
                else:
                    tt = True
                take[i] = c_dom or ((not c_dom) and (not p_dom) and tt)
            else:
                take[i] = cJ[i, 0] <= pJ[i, 0]
        elif pf[i] or cf[i]:
            take[i] = cf[i]
        else:
            take[i] = not (pv[i] < cv[i])


@njit(**JIT)
def merge(take, X, J, G, viol, feas, cX, cJ, cG, cv, cf):
    """Parent arrays (NP, .) become the next generation: child rows where ``take``."""
    # element by element: a row slice assignment costs more than copying its 22 floats
    for i in range(X.shape[0]):
        if take[i]:
            for j in range(X.shape[1]):
                X[i, j] = cX[i, j]
            J[i, 0] = cJ[i, 0]
            J[i, 1] = cJ[i, 1]
            for c in range(G.shape[1]):
                G[i, c] = cG[i, c]
            viol[i] = cv[i]
            feas[i] = cf[i]


@njit(**JIT)
def rows_equal(A, i, B, j):
    for c in range(A.shape[1]):
        if A[i, c] != B[j, c]:
            return False
    return True


@njit(**JIT)
def archive_update(aX, aJ, na, X, J, feas, n):
    """Feasible non-dominated members of archive[:na] U feasible rows of X[:n], deduplicated
    (:func:`archive_insert` of every feasible row)."""
    return archive_insert(aX, aJ, na, X, J, feas, feas, n)


@njit(**JIT)
def archive_insert(aX, aJ, na, X, J, feas, sel, n):
    """Feasible non-dominated members of archive[:na] U the feasible rows of X[:n] where sel
    (n,) is True, deduplicated (``update_archive`` of the archive and those rows).

    aX (cap, 6), aJ (cap, 2): the archive (its members are feasible, mutually non-dominated and
    distinct, which every archive this loop produces is). Returns (aX, aJ, na), reallocated when
    the capacity is exceeded (the archive is uncapped, as in the reference).

    Same members in the same order as ``update_archive``: a candidate equal (==, as np.unique's
    field-wise comparison) to an earlier pool row is dropped even if that row is later removed;
    the others are inserted one by one, which gives the same set as the batch filter because
    dominance is a strict partial order.
    """
    na0 = na
    cand = np.empty(n, np.int64)
    nc = 0
    for r in range(n):
        if not (feas[r] and sel[r]):
            continue
        dup = False
        for q in range(na0):
            if rows_equal(aX, q, X, r):
                dup = True
                break
        if not dup:
            for t in range(nc):
                if rows_equal(X, cand[t], X, r):
                    dup = True
                    break
        if not dup:
            cand[nc] = r
            nc += 1
    if na + nc > aX.shape[0]:
        cap = max(na + nc, 2 * aX.shape[0])
        nX = np.empty((cap, aX.shape[1]))
        nJ = np.empty((cap, 2))
        nX[:na] = aX[:na]
        nJ[:na] = aJ[:na]
        aX, aJ = nX, nJ
    for t in range(nc):
        r = cand[t]
        c0 = J[r, 0]
        c1 = J[r, 1]
        dominated = False
        for q in range(na):
            if dominates2(aJ[q, 0], aJ[q, 1], c0, c1):
                dominated = True
                break
        if dominated:
            continue
        w = 0
        for q in range(na):
            if not dominates2(c0, c1, aJ[q, 0], aJ[q, 1]):
                if w != q:
                    copy_row(aX, w, aX, q)  # element by element: a row assignment builds views
                    aJ[w, 0] = aJ[q, 0]
                    aJ[w, 1] = aJ[q, 1]
                w += 1
        na = w
        copy_row(aX, na, X, r)
        aJ[na, 0] = c0
        aJ[na, 1] = c1
        na += 1
    return aX, aJ, na


@njit(**JIT)
def front_mask(J, feas, n, mask):
    """mask (n,): feasible rows that no feasible row dominates (``online._front_of``)."""
    for i in range(n):
        mask[i] = feas[i]
    for i in range(n):
        if not feas[i]:
            continue
        for j in range(n):
            if feas[j] and dominates2(J[j, 0], J[j, 1], J[i, 0], J[i, 1]):
                mask[i] = False
                break
