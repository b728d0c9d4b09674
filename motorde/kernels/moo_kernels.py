"""numba kernels of the NSGA-II / PSO ranking in the Python on-line loop of Exp 4.

With ``optimiser.engine: numba`` Exp 4 runs whole in ``dc_kernels.run_closed_loop_moo``; these two
serve the engine before it, ``dc_motor.closed_loop(..., whole_run=False)`` (the numpy optimisers
around the compiled window problem), which stays as the benchmark baseline and test reference.

Each mirrors a numpy reference and returns the *same* result (integers, or the same floating-point
expression in the same order), tested in ``tests/test_exp4_engines.py``:

==========================  ==========================================================
kernel                      numpy reference
==========================  ==========================================================
``nondominated_rank``       ``optimisers.pareto.nondominated_sort``
``crowding_finite``         the per-objective loop of ``optimisers.nsga2.crowding_distance``
==========================  ==========================================================

Why compiled: with the window problem in ``dc_kernels.evaluate_window``, these two dominated the
profile of an NSGA-II run (a front-peeling loop of ~16 numpy calls per generation, 29,500
generations per run). They are self-contained in this file because numba's on-disk cache
(``cache=True``) only checks the timestamp of the file a function is defined in.
"""
from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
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


@njit(cache=True)
def crowding_finite(Jf, rank):
    """(N,) crowding distance of the rows of Jf (N, M), all finite, within their front ``rank``.

    Per objective k, members are ordered by (rank, Jf[:, k], index), the order of the
    reference's stable ``np.lexsort((Jf[:, k], rank))``; the two extremes of each front get
    +inf, every other member (f_next - f_prev) / (f_max - f_min) (0 for a zero range), added
    to the distance objective after objective, as the reference's ``dist[order] += d`` does.
    """
    n, m = Jf.shape
    dist = np.zeros(n)
    order = np.empty(n, np.int64)
    for k in range(m):
        # insertion sort (N ~ 50): shifting only on "strictly before" keeps ties in index order
        for i in range(n):
            j = i
            while j > 0:
                q = order[j - 1]
                if rank[i] < rank[q] or (rank[i] == rank[q] and Jf[i, k] < Jf[q, k]):
                    order[j] = q
                    j -= 1
                else:
                    break
            order[j] = i
        s = 0
        while s < n:
            e = s
            while e + 1 < n and rank[order[e + 1]] == rank[order[s]]:
                e += 1
            span = Jf[order[e], k] - Jf[order[s], k]
            for t in range(s, e + 1):
                if t == s or t == e:
                    d = np.inf
                elif span > 0:
                    d = (Jf[order[t + 1], k] - Jf[order[t - 1], k]) / span
                else:
                    d = 0.0
                dist[order[t]] += d
            s = e + 1
    return dist
