"""The external memory never holds a dominated, infeasible or duplicate member."""
import numpy as np
from hypothesis import given, settings, strategies as st

from motorde.core.problem import Population
from motorde.optimisers.archive import update_archive
from motorde.optimisers.pareto import dominates


def make(X, J, feas):
    n = len(X)
    return Population(np.asarray(X, float).reshape(n, -1), np.asarray(J, float).reshape(n, 2),
                      np.zeros((n, 1)), np.where(feas, 0.0, 1.0), np.asarray(feas, bool))


small = st.integers(0, 4).map(float)  # few distinct values -> many ties and duplicates


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(small, small, small, st.booleans()), min_size=0, max_size=15),
       st.lists(st.tuples(small, small, small, st.booleans()), min_size=1, max_size=15))
def test_archive_invariants(first, second):
    # Within a window J is a function of X; the decision vector here is (x, J1, J2).
    arch = Population.empty(3, 2, 1)
    for batch in (first, second):
        if not batch:
            continue
        X = [[b[0], b[1], b[2]] for b in batch]
        J = [[b[1], b[2]] for b in batch]
        arch = update_archive(arch, make(X, J, [b[3] for b in batch]))
        assert arch.feasible.all()
        n = len(arch)
        for a in range(n):
            for b in range(n):
                if a != b:
                    assert not dominates(arch.J[a], arch.J[b])
                    assert not np.array_equal(arch.X[a], arch.X[b])
        # nothing feasible that was offered and is non-dominated overall is lost
        offered = [(b[0], b[1], b[2]) for b in batch if b[3]]
        for x, j1, j2 in offered:
            if not dominates(arch.J, np.array([j1, j2])).any():
                assert any(np.allclose(arch.J[k], [j1, j2]) for k in range(n))
