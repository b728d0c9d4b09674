"""External memory of feasible non-dominated solutions (Section III.B.4, Algorithm 1 line 25)."""
from __future__ import annotations

import numpy as np

from motorde.core.problem import Population
from motorde.optimisers.pareto import nondominated_mask


def update_archive(archive: Population, candidates: Population) -> Population:
    """Keep the feasible non-dominated members of ``archive`` U ``candidates``.

    Duplicates (identical decision vectors) are dropped, keeping the first occurrence, so
    existing members keep their place. The archive is not capped (the induced initial
    population takes at most NP/2 of it).
    """
    pool = Population.concat(archive, candidates.take(np.flatnonzero(candidates.feasible)))
    if len(pool) == 0:
        return pool
    _, first = np.unique(pool.X, axis=0, return_index=True)
    pool = pool.take(np.sort(first))
    return pool.take(np.flatnonzero(nondominated_mask(pool.J)))
