"""NSGA-II of Exp 4 (``optimisers.nsga2``): constrained non-dominated ranks, crowding distance,
survival, the tournaments, SBX and polynomial mutation, and one generation on the window problem.
``nondominated_rank`` and ``crowding_finite`` also serve the Python on-line loop of Exp 4
(``moo_kernels``).
"""
from __future__ import annotations

import numpy as np
from numba import njit

from motorde.kernels.dc.codes import CH_FEASIBILITY_RULES, D, JIT, M_CH, M_ETA_C, M_ETA_M, M_P_C, M_P_M, M_P_VAR
from motorde.kernels.dc.rng import draw_double, pcg_permutation
from motorde.kernels.dc.scalar import copy_row, dominates2, nan_last_less, np_clip, np_maximum, power_into
from motorde.kernels.dc.window import W_LOWER, W_UPPER, evaluate_rows


# The window's generations draw from the inline PCG64 stream in the reference's order and shapes
# (permutations by numpy's shuffle, ``integers`` by Lemire, every block of uniforms row-major),
# with the reference's expressions element by element and numpy's own power loop where the
# reference calls np.power (the PSO's likewise). Settings arrive as the float array mopt
# (``families.dc_motor.fast.encode_moo_options``).


@njit(**JIT)
def front_ranks(J, idx, m, rank, order, last):
    """rank[idx[t]], t < m: the non-dominated front of each row idx[:m] of J (., 2), 0 = not
    dominated (``pareto.nondominated_sort`` of J[idx[:m]]). Returns the number of fronts.
    order, last (>= m,) int64: scratch.

    The fronts are the unique layers of the dominance relation, so any exact method gives the
    reference's integers; two objectives allow a sort instead of Deb's m^2 comparisons. A row with
    a NaN objective compares False both ways, so it dominates nothing and nothing dominates it:
    front 0, left out of the rest. In lexicographic (J1, J2) order every dominator of a row comes
    before it and a front's members have non-increasing J2, so a row is dominated by some member
    of a front exactly when it is dominated by the front's latest member, which holds for the
    fronts before its own and no other (each member of a front is dominated from the one before):
    the row goes to the first front whose latest member does not dominate it (bisection).
    """
    n_fronts = 0
    k = 0
    for t in range(m):  # order <- the NaN-free rows in lexicographic order (insertion sort)
        q = idx[t]
        if np.isnan(J[q, 0]) or np.isnan(J[q, 1]):
            rank[q] = 0
            n_fronts = 1
            continue
        j = k
        while j > 0:
            p = order[j - 1]
            if J[q, 0] < J[p, 0] or (J[q, 0] == J[p, 0] and J[q, 1] < J[p, 1]):
                order[j] = p
                j -= 1
            else:
                break
        order[j] = q
        k += 1
    n_sorted = 0  # fronts of the sorted rows; last[f]: the latest member of front f
    for t in range(k):
        q = order[t]
        lo = 0
        hi = n_sorted
        while lo < hi:  # the first front whose latest member does not dominate q
            mid = (lo + hi) // 2
            if dominates2(J[last[mid], 0], J[last[mid], 1], J[q, 0], J[q, 1]):
                lo = mid + 1
            else:
                hi = mid
        last[lo] = q
        rank[q] = lo
        if lo == n_sorted:
            n_sorted += 1
    return max(n_fronts, n_sorted)


@njit(**JIT)
def constrained_rank_into(J, viol, feas, n, rank, rk):
    """rank (n,): ``nsga2.constrained_rank`` of rows 0..n-1. Feasible rows: their non-dominated
    front; infeasible rows: after the last feasible front, one front per distinct violation
    (np.unique: ascending, NaN last and equal to NaN). rk: the ranking scratch of ``moo_workspace``."""
    idx, idx2, order, last = rk
    nf = 0
    ni = 0
    for i in range(n):
        if feas[i]:
            idx[nf] = i
            nf += 1
        else:
            idx2[ni] = i
            ni += 1
    n_fronts = 0
    if nf > 0:
        n_fronts = front_ranks(J, idx, nf, rank, order, last)
    for t in range(1, ni):  # insertion sort by violation; ties keep index order
        q = idx2[t]
        j = t
        while j > 0 and nan_last_less(viol[q], viol[idx2[j - 1]]):
            idx2[j] = idx2[j - 1]
            j -= 1
        idx2[j] = q
    dense = 0
    for t in range(ni):
        if t > 0:
            a = viol[idx2[t]]
            b = viol[idx2[t - 1]]
            if not (a == b or (np.isnan(a) and np.isnan(b))):
                dense += 1
        rank[idx2[t]] = n_fronts + dense


@njit(**JIT)
def by_rank(rank, n, base, gstart):
    """base[:n]: rows 0..n-1 ordered by rank, index order within a rank (a stable counting sort);
    gstart[r]..gstart[r+1]: the positions of rank r. Ranks are < n. Returns the number of ranks."""
    n_r = 0
    for i in range(n):
        n_r = max(n_r, rank[i] + 1)
    for r in range(n_r + 1):
        gstart[r] = 0
    for i in range(n):
        gstart[rank[i] + 1] += 1
    for r in range(n_r):
        gstart[r + 1] += gstart[r]
    for i in range(n):  # gstart[r] is the next free slot of rank r, then restored below
        base[gstart[rank[i]]] = i
        gstart[rank[i]] += 1
    for r in range(n_r, 0, -1):
        gstart[r] = gstart[r - 1]
    gstart[0] = 0
    return n_r


@njit(**JIT)
def crowding_into(J, rank, n, dist, cw):
    """dist (n,): ``nsga2.crowding_distance(J[:n], rank[:n])``.

    Non-finite objectives are replaced by their column's largest finite value (0 when there is
    none); per objective the members of each front are ordered by (value, index), the order of the
    reference's stable lexsort, the two extremes get +inf and the others (f_next - f_prev) / span
    (0 for a zero span), added objective after objective. cw: the crowding scratch of
    ``moo_workspace``."""
    Jf, base, order, gstart = cw[0], cw[1], cw[2], cw[3]
    for k in range(2):
        cmax = -np.inf
        for i in range(n):
            if np.isfinite(J[i, k]) and J[i, k] > cmax:
                cmax = J[i, k]
        repl = cmax if np.isfinite(cmax) else 0.0
        for i in range(n):
            Jf[i, k] = J[i, k] if np.isfinite(J[i, k]) else repl
    n_r = by_rank(rank, n, base, gstart)
    for i in range(n):
        dist[i] = 0.0
    for k in range(2):
        for r in range(n_r):
            s = gstart[r]
            e = gstart[r + 1]
            for t in range(s, e):  # insertion sort of the front by objective k, stable
                q = base[t]
                j = t
                while j > s and Jf[q, k] < Jf[order[j - 1], k]:
                    order[j] = order[j - 1]
                    j -= 1
                order[j] = q
            span = Jf[order[e - 1], k] - Jf[order[s], k]
            for t in range(s, e):
                if t == s or t == e - 1:
                    d = np.inf
                elif span > 0:
                    d = (Jf[order[t + 1], k] - Jf[order[t - 1], k]) / span
                else:
                    d = 0.0
                dist[order[t]] += d


@njit(**JIT)
def crowding_finite(Jf, rank):
    """(N,) crowding distance of the rows of Jf (N, M = 2), all finite, within their front
    ``rank`` (N,) >= 0: :func:`crowding_into` with its own scratch (the per-objective loop of
    ``nsga2.crowding_distance`` for the Python-loop engine, ``moo_kernels``)."""
    if Jf.shape[1] != 2:
        raise ValueError("crowding_finite: two objectives")
    n = Jf.shape[0]
    n_r = 0
    for i in range(n):
        n_r = max(n_r, rank[i] + 1)
    m = max(n, n_r)
    dist = np.zeros(n)
    if n > 0:
        crowding_into(Jf, rank, n, dist, (np.empty((n, 2)), np.zeros(m, np.int64), np.zeros(m, np.int64),
                                          np.zeros(m + 1, np.int64)))
    return dist


@njit(**JIT)
def nondominated_rank(J):
    """Front rank (N,) int64 of every row of J (N, M), 0 = non-dominated (Deb's fast sort).

    Dominance as ``pareto.dominates``: a <= b in every objective and a < b in one; a NaN
    compares False, exactly as in numpy. Fronts are peeled in the same way as the reference.
    """
    n, m = J.shape
    dom = np.zeros((n, n), np.bool_)
    counts = np.zeros(n, np.int64)
    for a in range(n):
        for b in range(n):
            le = True
            lt = False
            for k in range(m):
                if not (J[a, k] <= J[b, k]):
                    le = False
                    break
                if J[a, k] < J[b, k]:
                    lt = True
            if le and lt:
                dom[a, b] = True
                counts[b] += 1
    rank = np.full(n, -1, np.int64)
    cur = np.empty(n, np.int64)
    nc = 0
    for i in range(n):
        if counts[i] == 0:
            cur[nc] = i
            nc += 1
    r = 0
    while nc > 0:
        for t in range(nc):
            rank[cur[t]] = r
        for t in range(nc):
            a = cur[t]
            for b in range(n):
                if dom[a, b]:
                    counts[b] -= 1
        for t in range(nc):
            counts[cur[t]] = -1  # ranked: never 0 again
        nc = 0
        for i in range(n):
            if counts[i] == 0:
                cur[nc] = i
                nc += 1
        r += 1
    return rank


@njit(**JIT)
def survivor_order(st, rank, crowd, n, key, order):
    """order[:n]: ``np.lexsort((rng.random(n), -crowd, rank))`` (rank ascending, crowding
    descending, then the n fresh uniforms key (n,), then index), drawing the n uniforms."""
    for i in range(n):
        key[i] = draw_double(st)
    for i in range(n):
        j = i
        while j > 0:
            q = order[j - 1]
            if rank[i] < rank[q]:
                before = True
            elif rank[i] > rank[q]:
                before = False
            elif nan_last_less(-crowd[i], -crowd[q]):
                before = True
            elif nan_last_less(-crowd[q], -crowd[i]):
                before = False
            else:
                before = key[i] < key[q]  # equal keys: the lower index first, as it already is
            if not before:
                break
            order[j] = q
            j -= 1
        order[j] = i


@njit(**JIT)
def tournament_draws(st, n, n_winners, perm, coin):
    """The draws of a round of binary tournaments (``nsga2.tournament``): ceil(2 n_winners / n)
    permutations of 0..n-1, each drawn whole, then one coin per tournament."""
    n_perm = (2 * n_winners + n - 1) // n
    for p in range(n_perm):
        pcg_permutation(st, n, perm[p * n:(p + 1) * n])
    for i in range(n_winners):
        coin[i] = draw_double(st) < 0.5


@njit(**JIT)
def tournament_into(st, rank, crowd, n, n_winners, perm, coin, winners):
    """winners[:n_winners]: ``nsga2.tournament`` on the members 0..n-1. Competitors are consecutive
    pairs of ceil(2 n_winners / n) concatenated permutations (each drawn whole), then one coin per
    tournament; lower rank wins, then larger crowding, then the coin. perm (>= that many n,) int64,
    coin (>= n_winners,) bool: scratch."""
    tournament_draws(st, n, n_winners, perm, coin)
    for i in range(n_winners):
        a = perm[2 * i]
        b = perm[2 * i + 1]
        a_wins = rank[a] < rank[b] or (rank[a] == rank[b] and (crowd[a] > crowd[b] or (
            crowd[a] == crowd[b] and coin[i])))
        winners[i] = a if a_wins else b


@njit(**JIT)
def rules_tournament_into(st, J, viol, feas, n, n_winners, perm, coin, winners):
    """winners[:n_winners]: ``nsga2.rules_tournament`` on the members 0..n-1: the competitors and
    coins of :func:`tournament_into`, the winner by ``selection.feasibility_rules_wins``
    (feasible first, smaller violation, Pareto dominance, else the coin)."""
    tournament_draws(st, n, n_winners, perm, coin)
    for i in range(n_winners):
        a = perm[2 * i]
        b = perm[2 * i + 1]
        if feas[a] and feas[b]:
            a_dom = dominates2(J[a, 0], J[a, 1], J[b, 0], J[b, 1])
            b_dom = dominates2(J[b, 0], J[b, 1], J[a, 0], J[a, 1])
            a_wins = a_dom or ((not b_dom) and coin[i])
        elif feas[a] or feas[b]:
            a_wins = feas[a]
        else:
            a_wins = viol[a] < viol[b] or (viol[a] == viol[b] and coin[i])
        winners[i] = a if a_wins else b


@njit(**JIT)
def sbx_into(st, X, parents, n_pairs, lower, upper, eta, p_c, p_var, C, vw):
    """C rows 2i, 2i+1 (i < n_pairs) <- the bounded SBX children of X[parents[2i]], X[parents[2i+1]]
    (``nsga2.sbx``; C (2 n_pairs, 6)). Draws pair (n_pairs), var, u, swap (n_pairs, 6 each) in this
    order; the powers of the crossed variables are :func:`power_into`'s. vw: the variation scratch
    of ``moo_workspace``."""
    flag, u, ent, a1, a2 = vw[0], vw[1], vw[2], vw[3], vw[4]
    n = n_pairs
    for i in range(n):
        flag[i * D] = draw_double(st) < p_c  # the pair's flag, kept in its row's first slot below
    for i in range(n):
        pair = flag[i * D]
        for j in range(D):
            # var & pair & ... ; the pair flag is read before its slot is overwritten
            flag[i * D + j] = (draw_double(st) < p_var) and pair
    for q in range(n * D):
        u[q] = draw_double(st)
    nc = 0
    for i in range(n):
        for j in range(D):
            swap = draw_double(st) < 0.5
            p1 = X[parents[2 * i], j]
            p2 = X[parents[2 * i + 1], j]
            C[2 * i, j] = p1
            C[2 * i + 1, j] = p2
            if flag[i * D + j] and np.abs(p1 - p2) > 1e-14 and upper[j] > lower[j]:
                y1 = min(p1, p2)
                y2 = max(p1, p2)
                delta = y2 - y1
                a1[2 * nc] = 1.0 + 2.0 * (y1 - lower[j]) / delta
                a1[2 * nc + 1] = 1.0 + 2.0 * (upper[j] - y2) / delta
                ent[nc] = (i * D + j) * 2 + (1 if swap else 0)
                nc += 1
    power_into(a1, -(eta + 1.0), a2, 2 * nc)  # beta ** -(eta + 1)
    for t in range(2 * nc):
        uu = u[ent[t // 2] // 2]
        alpha = 2.0 - a2[t]
        a1[t] = uu * alpha if uu <= 1.0 / alpha else 1.0 / np_maximum(2.0 - uu * alpha, 1e-300)
    power_into(a1, 1.0 / (eta + 1.0), a2, 2 * nc)  # beta_q
    for t in range(nc):
        q = ent[t] // 2
        i = q // D
        j = q % D
        p1 = C[2 * i, j]
        p2 = C[2 * i + 1, j]
        y1 = min(p1, p2)
        y2 = max(p1, p2)
        delta = y2 - y1
        c1 = np_clip(0.5 * ((y1 + y2) - a2[2 * t] * delta), lower[j], upper[j])
        c2 = np_clip(0.5 * ((y1 + y2) + a2[2 * t + 1] * delta), lower[j], upper[j])
        if ent[t] % 2 == 1:
            c1, c2 = c2, c1
        C[2 * i, j] = c1
        C[2 * i + 1, j] = c2


@njit(**JIT)
def polynomial_mutation_into(st, C, n, lower, upper, eta, p_m, vw):
    """C[:n] (6 columns) <- ``nsga2.polynomial_mutation`` of C[:n], in place: draws mut, then u
    (n, 6 each); each mutated variable moves by Deb's bounded polynomial step, its two powers
    by :func:`power_into`, then is clipped to the box. vw: as :func:`sbx_into`."""
    flag, u, ent, a1, a2 = vw[0], vw[1], vw[2], vw[3], vw[4]
    for i in range(n):
        for j in range(D):
            flag[i * D + j] = draw_double(st) < p_m and upper[j] > lower[j]
    nm = 0
    for i in range(n):
        for j in range(D):
            uu = draw_double(st)
            if flag[i * D + j]:
                span = upper[j] - lower[j]
                u[nm] = uu
                if uu <= 0.5:
                    a1[nm] = np_maximum(1.0 - (C[i, j] - lower[j]) / span, 0.0)
                else:
                    a1[nm] = np_maximum(1.0 - (upper[j] - C[i, j]) / span, 0.0)
                ent[nm] = i * D + j
                nm += 1
    power_into(a1, eta + 1.0, a2, nm)
    for t in range(nm):
        uu = u[t]
        if uu <= 0.5:
            a1[t] = np_maximum(2.0 * uu + (1.0 - 2.0 * uu) * a2[t], 0.0)
        else:
            a1[t] = np_maximum(2.0 * (1.0 - uu) + 2.0 * (uu - 0.5) * a2[t], 0.0)
    power_into(a1, 1.0 / (eta + 1.0), a2, nm)
    for t in range(nm):
        i = ent[t] // D
        j = ent[t] % D
        dq = a2[t] - 1.0 if u[t] <= 0.5 else 1.0 - a2[t]
        span = upper[j] - lower[j]
        C[i, j] = np_clip(C[i, j] + dq * span, lower[j], upper[j])


@njit(**JIT)
def rank_and_crowding_into(J, viol, feas, n, rank, crowd, ws):
    """``nsga2.rank_and_crowding`` of rows 0..n-1: rank (n,) int64, crowd (n,)."""
    constrained_rank_into(J, viol, feas, n, rank, ws[2])
    crowding_into(J, rank, n, crowd, ws[3])


@njit(**JIT)
def nsga2_generation(st, W, pop, rank, crowd, ws, mopt):
    """One generation of ``nsga2.nsga2_optimise`` on the window W, pop (NP rows) and its rank and
    crowding replaced by the survivors': offspring (tournament, SBX, mutation), their evaluation,
    the (mu + lambda) survival of parents U children."""
    X, J, G, viol, feas = pop
    NP = X.shape[0]
    mX, mJ, mG, mv, mf, mrank, mcrowd, key, order = ws[0]
    cX, cJ, cG, cv, cf = ws[1]
    vw = ws[4]
    perm, coin, parents = ws[5]
    lower = W[W_LOWER]
    upper = W[W_UPPER]
    n_pairs = (NP + 1) // 2
    if mopt[M_CH] == CH_FEASIBILITY_RULES:
        rules_tournament_into(st, J, viol, feas, NP, 2 * n_pairs, perm, coin, parents)
    else:
        tournament_into(st, rank, crowd, NP, 2 * n_pairs, perm, coin, parents)
    sbx_into(st, X, parents, n_pairs, lower, upper, mopt[M_ETA_C], mopt[M_P_C], mopt[M_P_VAR], cX, vw)
    polynomial_mutation_into(st, cX, NP, lower, upper, mopt[M_ETA_M], mopt[M_P_M], vw)
    evaluate_rows(W, cX, NP, cJ, cG, cv, cf)
    for i in range(NP):  # Population.concat(pop, child)
        copy_row(mX, i, X, i)
        copy_row(mJ, i, J, i)
        copy_row(mG, i, G, i)
        mv[i] = viol[i]
        mf[i] = feas[i]
        copy_row(mX, NP + i, cX, i)
        copy_row(mJ, NP + i, cJ, i)
        copy_row(mG, NP + i, cG, i)
        mv[NP + i] = cv[i]
        mf[NP + i] = cf[i]
    rank_and_crowding_into(mJ, mv, mf, 2 * NP, mrank, mcrowd, ws)
    survivor_order(st, mrank, mcrowd, 2 * NP, key, order)
    for t in range(NP):
        q = order[t]
        copy_row(X, t, mX, q)
        copy_row(J, t, mJ, q)
        copy_row(G, t, mG, q)
        viol[t] = mv[q]
        feas[t] = mf[q]
        rank[t] = mrank[q]
        crowd[t] = mcrowd[q]
