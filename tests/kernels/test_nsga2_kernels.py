"""The compiled NSGA-II of Exp 4 (``dc_kernels``) against ``optimisers.nsga2``, kernel by kernel.

Every comparison is exact (``np.array_equal``): the kernels draw the Generator's numbers in the
reference's order (on its PCG64 state) and compute the reference's expressions element by
element, np.power through numpy's own loop.
"""
import numpy as np
import pytest

from motorde.core.problem import Population
from motorde.kernels import dc_kernels as K
from motorde.optimisers import nsga2

NP = 30
LOWER = np.array([0.0, 0.0, 0.0, 0.0, 0.0, -150.0])
UPPER = np.array([2.0, 1200.0, 5.0, 100.0, 10.0, 150.0])


def _workspace():
    mopt = np.zeros(K.N_MOPT)
    mopt[K.M_CAP] = NP
    return K.moo_workspace(NP, mopt)


def _populations(n_cases: int = 400):
    """(J (n, 2), violation (n,), feasible (n,)) with ties, duplicates, inf, NaN and repeated
    violations: the cases the ranking must survive."""
    r = np.random.default_rng(17)
    for case in range(n_cases):
        n = int(r.integers(1, 2 * NP + 1))
        J = r.random((n, 2))
        if case % 2:
            J = np.round(J * 5) / 5  # exact ties and duplicates
        if case % 3 == 0:
            J[:, 1] = 1.0 - J[:, 0] + 0.1 * r.random(n)  # a few long fronts, as near convergence
        if case % 7 == 0:
            J[r.integers(0, n), r.integers(0, 2)] = np.inf
        if case % 11 == 0:
            J[r.integers(0, n), r.integers(0, 2)] = np.nan  # front 0, outside the sort
        if case % 13 == 0:
            J[r.random(n) < 0.4, int(r.integers(0, 2))] = np.nan  # several, or all
        v = np.where(r.random(n) < 0.3, np.round(r.random(n) * 4) / 2 + 0.5, 0.0)
        if case % 5 == 0:
            v[r.random(n) < 0.2] = np.inf
        yield J, v, v == 0.0


def _pop(J, v, f):
    return Population(np.zeros((len(J), 6)), J, np.zeros((len(J), 0)), v, f)


def test_constrained_rank_equals_the_reference():
    ws = _workspace()
    for J, v, f in _populations():
        rank = np.full(len(J), -7, np.int64)
        K.constrained_rank_into(J, v, f, len(J), rank, ws[2])
        assert np.array_equal(rank, nsga2.constrained_rank(_pop(J, v, f)))


def test_crowding_distance_equals_the_reference():
    ws = _workspace()
    for J, v, f in _populations():
        rank = nsga2.constrained_rank(_pop(J, v, f)).astype(np.int64)
        dist = np.full(len(J), -1.0)
        K.crowding_into(J, rank, len(J), dist, ws[3])
        assert np.array_equal(dist, nsga2.crowding_distance(J, rank))


def test_survivor_order_is_the_reference_lexsort():
    key, order = np.empty(2 * NP), np.zeros(2 * NP, np.int64)
    for i, (J, v, f) in enumerate(_populations(150)):
        n = len(J)
        rank, crowd = nsga2.rank_and_crowding(_pop(J, v, f))
        g_ref, g = np.random.default_rng(i), np.random.default_rng(i)
        ref = np.lexsort((g_ref.random(n), -crowd, rank))
        st = K.pcg_state(g)
        K.survivor_order(st, rank.astype(np.int64), crowd, n, key, order)
        assert np.array_equal(order[:n], ref)
        K.set_pcg_state(g, st)
        assert g.bit_generator.state == g_ref.bit_generator.state


@pytest.mark.parametrize("n", [3, 4, 25, 30])
def test_tournament_equals_the_reference(n):
    perm, coin, winners = np.zeros(4 * n, np.int64), np.zeros(n + 1, bool), np.zeros(n + 1, np.int64)
    r = np.random.default_rng(n)
    for s in range(50):
        rank = r.integers(0, 3, n).astype(np.int64)
        crowd = np.where(r.random(n) < 0.2, np.inf, np.round(r.random(n) * 3) / 3)
        n_winners = 2 * ((n + 1) // 2)
        g_ref, g = np.random.default_rng(s), np.random.default_rng(s)
        ref = nsga2.tournament(rank, crowd, n_winners, g_ref)
        st = K.pcg_state(g)
        K.tournament_into(st, rank, crowd, n, n_winners, perm, coin, winners)
        assert np.array_equal(winners[:n_winners], ref)
        K.set_pcg_state(g, st)
        assert g.bit_generator.state == g_ref.bit_generator.state


def _parents(r, n_rows):
    X = LOWER + r.random((n_rows, 6)) * (UPPER - LOWER)
    X[0] = LOWER                # on the bounds
    X[1] = UPPER
    X[2] = X[3]                 # identical parents: not crossed (|p1 - p2| <= 1e-14)
    X[4, 2] = X[5, 2] + 1e-15
    return X


@pytest.mark.parametrize("eta", [20.0, 2.0, 0.5, 0.0])
@pytest.mark.parametrize("p_c, p_var", [(0.9, 0.5), (1.0, 1.0)])
def test_sbx_equals_the_reference(eta, p_c, p_var):
    ws = _workspace()
    n_pairs = (NP + 1) // 2
    C = ws[1][0]
    for s in range(20):
        r = np.random.default_rng(s)
        X = _parents(r, NP)
        parents = r.integers(0, NP, 2 * n_pairs).astype(np.int64)
        parents[:2] = [2, 3]
        parents[2:4] = [4, 5]
        g_ref, g = np.random.default_rng(100 + s), np.random.default_rng(100 + s)
        C1, C2 = nsga2.sbx(X[parents[0::2]], X[parents[1::2]], LOWER, UPPER, eta, p_c, p_var, g_ref)
        st = K.pcg_state(g)
        K.sbx_into(st, X, parents, n_pairs, LOWER, UPPER, eta, p_c, p_var, C, ws[4])
        assert np.array_equal(C[0::2], C1) and np.array_equal(C[1::2], C2)
        K.set_pcg_state(g, st)
        assert g.bit_generator.state == g_ref.bit_generator.state


@pytest.mark.parametrize("eta", [20.0, 2.0, 0.5])
@pytest.mark.parametrize("p_m", [1.0 / 6.0, 1.0])
def test_polynomial_mutation_equals_the_reference(eta, p_m):
    ws = _workspace()
    for s in range(20):
        X = _parents(np.random.default_rng(s), NP)
        g_ref, g = np.random.default_rng(200 + s), np.random.default_rng(200 + s)
        ref = nsga2.polynomial_mutation(X, LOWER, UPPER, eta, p_m, g_ref)
        C = X.copy()
        st = K.pcg_state(g)
        K.polynomial_mutation_into(st, C, NP, LOWER, UPPER, eta, p_m, ws[4])
        assert np.array_equal(C, ref)
        K.set_pcg_state(g, st)
        assert g.bit_generator.state == g_ref.bit_generator.state


def test_rules_tournament_equals_the_reference():
    """constraint_handling feasibility_rules: ``rules_tournament_into`` against
    ``nsga2.rules_tournament`` on populations with ties, duplicates, inf, NaN and repeated
    violations: the same winners, the same stream after."""
    coin, winners = np.zeros(2 * NP, np.bool_), np.zeros(2 * NP, np.int64)
    for case, (J, v, f) in enumerate(_populations(120)):
        n = len(J)
        pop = Population(np.zeros((n, 6)), J, np.zeros((n, 14)), v, f)
        n_w = 2 * ((n + 1) // 2)
        g_ref, g = np.random.default_rng(case), np.random.default_rng(case)
        ref = nsga2.rules_tournament(pop, n_w, g_ref)
        st = K.pcg_state(g)
        p = np.zeros(((2 * n_w + n - 1) // n) * n, np.int64)
        K.rules_tournament_into(st, J, v, f, n, n_w, p, coin, winners)
        assert np.array_equal(winners[:n_w], ref), case
        K.set_pcg_state(g, st)
        assert g.bit_generator.state == g_ref.bit_generator.state
