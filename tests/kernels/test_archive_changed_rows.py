"""Offering only the replaced rows to the memory (``archive_insert`` with the merge's take mask)
gives the memory that offering every row gives (``archive_update``), member for member and in
order, as long as every member's J is the J of its X (the memory re-evaluated on the window).

Generations are simulated on a small grid of candidates, so that duplicates (among the rows and
between rows and members), ties and dominated rows are common; J and the feasibility are fixed
functions of X, as on one window.
"""
import numpy as np
import pytest

from motorde.kernels import dc_kernels as K


def _table(rng, n_points: int):
    """A grid of candidate X (n_points, 6), their J (n_points, 2) with ties, their feasibility."""
    X = rng.integers(0, 3, (n_points, 6)).astype(float)
    J = rng.integers(0, 6, (n_points, 2)).astype(float)
    feas = rng.random(n_points) < 0.7
    return X, J, feas


def _run(seed: int, stale: bool) -> bool:
    """Both memories through 30 generations; -> whether they stayed equal."""
    rng = np.random.default_rng(seed)
    NP = int(rng.integers(4, 30))
    tX, tJ, tf = _table(rng, int(rng.integers(5, 60)))
    idx = rng.integers(0, len(tX), NP)
    X, J, feas = tX[idx].copy(), tJ[idx].copy(), tf[idx].copy()
    # the window starts from a memory of earlier members (their J on this window) and offers
    # its whole population once, as solve_window does
    start = rng.integers(0, len(tX), int(rng.integers(0, 8)))
    sJ = tJ[start] + (rng.integers(0, 4, (len(start), 2)) if stale else 0)
    aX0, aJ0, na0 = K.archive_update(np.empty((2, 6)), np.empty((2, 2)), 0, tX[start], sJ, tf[start], len(start))
    full = K.archive_update(aX0.copy(), aJ0.copy(), na0, X, J, feas, NP)
    part = K.archive_update(aX0.copy(), aJ0.copy(), na0, X, J, feas, NP)
    for _ in range(30):
        take = rng.random(NP) < rng.random()
        new = rng.integers(0, len(tX), NP)
        X[take], J[take], feas[take] = tX[new[take]], tJ[new[take]], tf[new[take]]
        full = K.archive_update(*full, X, J, feas, NP)
        part = K.archive_insert(*part, X, J, feas, take, NP)
        if not (full[2] == part[2] and np.array_equal(full[0][:full[2]], part[0][:part[2]])
                and np.array_equal(full[1][:full[2]], part[1][:part[2]])):
            return False
    return True


@pytest.mark.parametrize("seed", range(40))
def test_replaced_rows_only_give_the_same_memory(seed):
    assert _run(seed, stale=False)


def test_a_stale_memory_needs_every_row():
    """With members whose J is from an earlier window (no re-evaluation) the shortcut can give
    another memory, which is why the kernel offers every row then."""
    assert not all(_run(seed, stale=True) for seed in range(40))
