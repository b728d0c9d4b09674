"""Pareto dominance (Definition 4 of the DC-motor paper) on objective arrays."""
from __future__ import annotations

import numpy as np


def dominates(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``A`` dominates ``B`` row-wise (minimisation); A, B broadcast to (..., M). Returns (...)."""
    return np.all(A <= B, axis=-1) & np.any(A < B, axis=-1)


def nondominated_mask(J: np.ndarray) -> np.ndarray:
    """(N,) bool: rows of J (N, M) that no other row dominates. O(N^2 M), N is small here."""
    if J.shape[0] == 0:
        return np.zeros(0, dtype=bool)
    dom = dominates(J[:, None, :], J[None, :, :])  # dom[a, b]: a dominates b
    return ~dom.any(axis=0)


def nondominated_sort(J: np.ndarray) -> np.ndarray:
    """Front rank (N,) of every row, 0 = non-dominated (Deb et al. 2002, fast sort)."""
    N = J.shape[0]
    rank = np.full(N, -1, dtype=int)
    if N == 0:
        return rank
    dom = dominates(J[:, None, :], J[None, :, :])
    counts = dom.sum(axis=0)  # how many dominate each row
    current = np.flatnonzero(counts == 0)
    r = 0
    while current.size:
        rank[current] = r
        counts = counts - dom[current].sum(axis=0)
        counts[rank >= 0] = -1
        current = np.flatnonzero(counts == 0)
        r += 1
    return rank
