"""Pareto dominance (Definition 4 of the DC-motor paper) on objective arrays."""
from __future__ import annotations

import numpy as np


def dominates(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A`` dominates ``B`` row-wise (minimisation); A, B broadcast to (..., M). Returns (...)."""
    return np.all(A <= B, axis=-1) & np.any(A < B, axis=-1)


def dominance_matrix(J: np.ndarray) -> np.ndarray:
    """(N, N) bool, [a, b] True when row a of J (N, M) dominates row b.

    The same comparisons as ``dominates(J[:, None], J[None, :])`` (NaN compares False, so a
    NaN row neither dominates nor is dominated through that objective), built one objective
    column at a time: for the small M here this avoids the (N, N, M) temporaries and axis
    reductions, which dominated the NSGA-II / PSO profiles (thousands of calls per run).
    """
    n, m = J.shape
    le = np.ones((n, n), dtype=bool)
    lt = np.zeros((n, n), dtype=bool)
    for k in range(m):  # M objectives (2 here); N stays vectorised
        col = J[:, k]
        le &= col[:, None] <= col[None, :]
        lt |= col[:, None] < col[None, :]
    return le & lt


def nondominated_mask(J: np.ndarray) -> np.ndarray:
    """(N,) bool: rows of J (N, M) that no other row dominates. O(N^2 M), N is small here."""
    if J.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    return ~dominance_matrix(J).any(axis=0)


def nondominated_sort(J: np.ndarray) -> np.ndarray:
    """Front rank (N,) of every row, 0 = non-dominated (Deb et al. 2002, fast sort)."""
    N = J.shape[0]
    rank = np.full(N, -1, dtype=int)
    if N == 0:
        return rank
    dom = dominance_matrix(J)
    counts = dom.sum(axis=0)  # how many dominate each row
    current = np.flatnonzero(counts == 0)
    r = 0
    while current.size:
        rank[current] = r
        counts -= dom[current].sum(axis=0)
        # ranked rows leave the count: theirs go negative and only decrease from here, so
        # marking this front is enough (the same fronts as resetting every ranked row)
        counts[current] = -1
        current = np.flatnonzero(counts == 0)
        r += 1
    return rank
