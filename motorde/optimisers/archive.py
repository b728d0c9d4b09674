"""External memory of feasible non-dominated solutions (Section III.B.4, Algorithm 1 line 25)."""
from __future__ import annotations

import numpy as np

from motorde.core.problem import Population
from motorde.optimisers.pareto import nondominated_mask


# Above this pool size the O(N log N) np.unique is used; below it the O(N^2) pairwise
# comparison, which costs a fraction of np.unique(axis=0)'s fixed overhead at the pool sizes of
# the on-line loop (~50) and is called thousands of times per run.
_PAIRWISE_MAX = 256


def _first_occurrences(X: np.ndarray) -> np.ndarray:
    """Ascending indices of the first occurrence of each distinct row of X (N, D).

    The same rows as ``np.sort(np.unique(X, axis=0, return_index=True)[1])``: rows compare by
    float ==, as np.unique's per-field comparison does (archive members are feasible, hence
    finite, so NaN never arises).
    """
    n = X.shape[0]
    if n > _PAIRWISE_MAX:
        _, first = np.unique(X, axis=0, return_index=True)
        return np.sort(first)
    same = np.ones((n, n), dtype=bool)
    for j in range(X.shape[1]):  # D columns; N x N stays vectorised
        same &= X[:, None, j] == X[None, :, j]
    dup = np.tril(same, -1).any(axis=1)  # row i equals an earlier row
    return np.flatnonzero(~dup)


def update_archive(archive: Population, candidates: Population) -> Population:
    """Keep the feasible non-dominated members of ``archive`` U ``candidates``.

    Duplicates (identical decision vectors) are dropped, keeping the first occurrence, so
    existing members keep their place. The archive is not capped (the induced initial
    population takes at most NP/2 of it).
    """
    pool = Population.concat(archive, candidates.take(np.flatnonzero(candidates.feasible)))
    if len(pool) == 0:
        return pool
    pool = pool.take(_first_occurrences(pool.X))
    return pool.take(np.flatnonzero(nondominated_mask(pool.J)))
