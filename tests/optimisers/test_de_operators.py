"""Each of the nine operators of eq. (26) against vectors computed by hand; the distribution of
the distinct indices of Algorithm 1 line 16 under both samplers (chi-square)."""
import itertools

import numpy as np
import pytest
from scipy import stats

from motorde.optimisers.de_variants import (INDEX_SAMPLERS, VARIANTS, binomial_mask, distinct_indices,
                                            exponential_mask, get_variant, min_population, repair, trial_vectors)

# Five individuals in D = 3, chosen so every difference is easy to do by hand.
X = np.array([[0.0, 0.0, 0.0],
              [1.0, 2.0, 3.0],
              [2.0, 4.0, 6.0],
              [1.0, 1.0, 1.0],
              [4.0, 0.0, 2.0]])
# Row i uses indices R[i]; only row 0's result is checked by hand (indices 1, 2, 3, 4).
R = np.array([[1, 2, 3, 4], [0, 2, 3, 4], [0, 1, 3, 4], [0, 1, 2, 4], [0, 1, 2, 3]])
BEST = X[4]
F, K = 0.5, 0.25


def mutate(name):
    v = VARIANTS[name]
    order = np.array([4, 3, 2, 1, 0])  # rank position: row 4 best, row 0 worst
    return v.mutate(X, R, BEST, order, F, K)


def test_rand_1():
    # x_r1 + F (x_r2 - x_r3) = [1,2,3] + 0.5 ([2,4,6] - [1,1,1]) = [1.5, 3.5, 5.5]
    np.testing.assert_allclose(mutate("rand/1/bin")[0], [1.5, 3.5, 5.5])
    np.testing.assert_allclose(mutate("rand/1/exp")[0], [1.5, 3.5, 5.5])


def test_best_1():
    # x_best + F (x_r1 - x_r2) = [4,0,2] + 0.5 ([1,2,3] - [2,4,6]) = [3.5, -1, 0.5]
    np.testing.assert_allclose(mutate("best/1/bin")[0], [3.5, -1.0, 0.5])
    np.testing.assert_allclose(mutate("best/1/exp")[0], [3.5, -1.0, 0.5])


def test_current_to_rand_1():
    # x_i + K (x_r3 - x_i) + F (x_r1 - x_r2), x_0 = 0: 0.25 [1,1,1] + 0.5 ([1,2,3] - [2,4,6])
    expected = [0.25 - 0.5, 0.25 - 1.0, 0.25 - 1.5]
    np.testing.assert_allclose(mutate("current-to-rand/1")[0], expected)
    np.testing.assert_allclose(mutate("current-to-rand/1/bin")[0], expected)


def test_current_to_best_1():
    # 0 + 0.25 ([4,0,2] - 0) + 0.5 ([1,2,3] - [2,4,6]) = [1 - 0.5, 0 - 1, 0.5 - 1.5]
    expected = [0.5, -1.0, -1.0]
    np.testing.assert_allclose(mutate("current-to-best/1")[0], expected)
    np.testing.assert_allclose(mutate("current-to-best/1/bin")[0], expected)


def test_rand_2_dir_orders_pairs_by_rank():
    # pair (1, 2): rank 3 vs 2 -> w1 = 2, w2 = 1; pair (3, 4): rank 1 vs 0 -> w3 = 4, w4 = 3
    # w1 + F/2 (w1 - w2 + w3 - w4) = [2,4,6] + 0.25 ([1,2,3] + [3,-1,1]) = [3, 4.25, 7]
    np.testing.assert_allclose(mutate("rand/2/dir")[0], [3.0, 4.25, 7.0])


def test_printed_current_to_rand_bin_uses_best():
    v = get_variant("current-to-rand/1/bin", current_to_rand_bin_base="best")
    assert v.uses_best and v.mutate is VARIANTS["current-to-best/1/bin"].mutate


def test_all_nine_variants_are_registered():
    assert set(VARIANTS) == {"rand/1/bin", "best/1/bin", "rand/1/exp", "best/1/exp", "current-to-best/1/bin",
                             "current-to-rand/1/bin", "current-to-best/1", "current-to-rand/1", "rand/2/dir"}


@pytest.mark.parametrize("sampler", INDEX_SAMPLERS)
def test_distinct_indices_exclude_self_and_repeat_nothing(sampler):
    rng = np.random.default_rng(1)
    for NP, k in [(25, 4), (5, 4), (4, 3), (3, 2), (200, 3)]:
        for _ in range(20):
            R = distinct_indices(NP, k, rng, sampler)
            assert R.shape == (NP, k) and R.dtype == np.int64
            for i, row in enumerate(R):
                assert i not in row and len(set(row)) == k and row.min() >= 0 and row.max() < NP


@pytest.mark.parametrize("sampler", INDEX_SAMPLERS)
def test_distinct_indices_need_enough_population(sampler):
    with pytest.raises(ValueError, match="NP >= 5"):
        distinct_indices(4, 4, np.random.default_rng(0), sampler)
    assert min_population("rand/2/dir") == 5 and min_population("best/1/bin") == 3


def test_distinct_indices_name_the_samplers():
    with pytest.raises(ValueError, match="allowed sequential, argsort"):
        distinct_indices(5, 3, np.random.default_rng(0), "floyd")


def test_sequential_sampler_draws_k_bounded_integers_per_member():
    # column c is one integers(NP - 1 - c) per member: the stream the kernel reproduces
    # (tests/kernels/test_kernels_match_reference.py), k NP draws instead of NP^2
    g, h = np.random.default_rng(3), np.random.default_rng(3)
    distinct_indices(25, 3, g)
    for c in range(3):
        h.integers(24 - c, size=25)
    assert g.bit_generator.state == h.bit_generator.state


# --- the distribution: chi-square on the index pairs --------------------------------------
# Algorithm 1 line 16 asks for r1 != r2 != r3 (!= r4) != i drawn uniformly: every ordered k-tuple of
# distinct indices other than i equally likely, independently per member and per generation. So
# for each member i and each pair of positions (a, b), (r_a, r_b) is uniform over the (NP-1)(NP-2)
# ordered pairs without i. Tested with scipy's chi-square goodness of fit, with about 10 draws
# expected per cell: on the cells (i, r_a, r_b) for NP <= 10, and for larger NP (too many cells)
# on (i, r_a) and on the offsets ((r_a - i) mod NP, (r_b - i) mod NP), whose law is the same for
# every i. Fixed seeds make the test deterministic (numpy's integer streams are the same on every
# platform); the level 1e-4 per p-value keeps the ~180 of them at ~2 % false alarms for a correct
# sampler, and a biased sampler (linear probing, a plausible bug) is rejected with p < 1e-10 at
# the same sample sizes.
_ALPHA = 1e-4
_PER_CELL = 10
_FULL_TABLE_NP = 10


def _probing(n_pop, k, rng):
    """A biased sampler: each draw uniform on NP, moved on to the next free index on a clash."""
    R = np.empty((n_pop, k), np.int64)
    taken = np.arange(n_pop)[:, None]
    for c in range(k):
        r = rng.integers(n_pop, size=n_pop)
        clash = (r[:, None] == taken).any(axis=1)
        while clash.any():
            r[clash] = (r[clash] + 1) % n_pop
            clash = (r[:, None] == taken).any(axis=1)
        R[:, c] = r
        taken = np.concatenate([taken, r[:, None]], axis=1)
    return R


def _draws(sample, NP, k, cells, seed):
    rng = np.random.default_rng(seed)
    n_calls = -(-_PER_CELL * cells // NP)
    return np.concatenate([sample(NP, k, rng) for _ in range(n_calls)]).reshape(n_calls, NP, k)


def _pvalues(draws):
    """chi-square p-values of every pair of positions (and of each position alone) of draws
    (calls, NP, k)."""
    n_calls, NP, k = draws.shape
    i = np.broadcast_to(np.arange(NP)[None, :], (n_calls, NP)).ravel()
    R = draws.reshape(-1, k)
    out = {}
    for a in range(k):  # (i, r_a): NP (NP - 1) cells
        cell = i * NP + R[:, a]
        counts = np.bincount(cell, minlength=NP * NP).reshape(NP, NP)
        assert not counts[np.arange(NP), np.arange(NP)].any()
        out[f"(i, r{a + 1})"] = stats.chisquare(counts[~np.eye(NP, dtype=bool)]).pvalue
    off = (R - i[:, None]) % NP
    for a, b in itertools.combinations(range(k), 2):
        counts = np.bincount((off[:, a] - 1) * (NP - 1) + off[:, b] - 1, minlength=(NP - 1) ** 2)
        counts = counts.reshape(NP - 1, NP - 1)[~np.eye(NP - 1, dtype=bool)]
        out[f"offsets (r{a + 1}, r{b + 1})"] = stats.chisquare(counts).pvalue
        if NP <= _FULL_TABLE_NP:  # the full (i, r_a, r_b) table
            full = np.bincount((i * NP + R[:, a]) * NP + R[:, b], minlength=NP ** 3).reshape(NP, NP, NP)
            ii, aa, bb = np.meshgrid(*(np.arange(NP),) * 3, indexing="ij")
            ok = (ii != aa) & (ii != bb) & (aa != bb)
            assert not full[~ok].any()
            out[f"(i, r{a + 1}, r{b + 1})"] = stats.chisquare(full[ok]).pvalue
    return out


_SIZES = [(4, 2), (4, 3), (5, 4), (6, 3), (7, 4), (10, 3), (25, 2), (25, 3), (25, 4), (50, 3), (101, 4), (200, 3)]


# argsort (NP^2 draws and a sort per call) up to NP 50, to keep the suite short
@pytest.mark.parametrize("sampler,NP,k", [("sequential", NP, k) for NP, k in _SIZES]
                         + [("argsort", NP, k) for NP, k in _SIZES if NP <= 50])
def test_index_pairs_are_uniform(sampler, NP, k):
    cells = NP * (NP - 1) * (NP - 2) if NP <= _FULL_TABLE_NP else NP * (NP - 1)
    draws = _draws(lambda n, kk, rng: distinct_indices(n, kk, rng, sampler), NP, k, cells, seed=NP * 10 + k)
    low = {name: p for name, p in _pvalues(draws).items() if p < _ALPHA}
    assert not low, low


@pytest.mark.parametrize("NP,k", [(5, 3), (25, 3), (101, 3)])
def test_index_pair_test_rejects_a_biased_sampler(NP, k):
    cells = NP * (NP - 1) * (NP - 2) if NP <= _FULL_TABLE_NP else NP * (NP - 1)
    draws = _draws(_probing, NP, k, cells, seed=1)
    assert min(_pvalues(draws).values()) < 1e-10


def test_binomial_mask_always_takes_one_mutant_component():
    mask = binomial_mask(1000, 6, 0.0, np.random.default_rng(2))
    assert (mask.sum(axis=1) == 1).all()
    full = binomial_mask(1000, 6, 1.0, np.random.default_rng(2))
    assert full.all()


def test_exponential_mask_is_one_cyclic_run():
    mask = exponential_mask(2000, 6, 0.8, np.random.default_rng(3))
    for row in mask:
        # a single contiguous run on the circle: exactly one False->True transition (or all True)
        rises = np.sum(row & ~np.roll(row, 1))
        assert row.all() or rises == 1
    # Storn-Price: P(L >= 2) = CR, so the mean run length is sum_{l=0}^{D-1} CR^l
    mean_len = mask.sum(axis=1).mean()
    assert abs(mean_len - sum(0.8 ** l for l in range(6))) < 0.1


def test_crossover_keeps_parent_components_outside_mask():
    rng = np.random.default_rng(4)
    Xp = rng.random((25, 6))
    U = trial_vectors(VARIANTS["rand/1/bin"], Xp, np.arange(25), 0.5, 0.0, 0.3, rng)
    changed = U != Xp
    assert changed.any(axis=1).all()          # j_rand: every trial differs somewhere
    assert (~changed).any()                   # CR = 0.3 keeps many parent components


@pytest.mark.parametrize("mode", ["clip", "reflect", "resample"])
def test_repair_stays_in_box(mode):
    rng = np.random.default_rng(5)
    lo, hi = np.zeros(3), np.array([1.0, 2.0, 3.0])
    U = rng.normal(0, 5, size=(200, 3))
    V = repair(U, lo, hi, mode, rng)
    assert (V >= lo).all() and (V <= hi).all()
    inside = ((U >= lo) & (U <= hi))
    np.testing.assert_array_equal(V[inside], U[inside])


def test_reflect_mirrors_about_the_bound():
    V = repair(np.array([[-0.25, 2.5]]), np.zeros(2), np.array([1.0, 2.0]), "reflect", np.random.default_rng(0))
    np.testing.assert_allclose(V, [[0.25, 1.5]])


def _rand2dir_row0(order_mode: str, J, viol, feas):
    """Row 0's rand/2/dir mutant on X, R (pairs (1, 2) and (3, 4)) under ``optimiser.dir_order``."""
    from motorde.core.problem import Population
    from motorde.optimisers.mde import dir_precedence

    pop = Population(X, np.asarray(J, float), np.zeros((5, 1)), np.asarray(viol, float), np.asarray(feas, bool))
    order = np.array([4, 3, 2, 1, 0])
    return VARIANTS["rand/2/dir"].mutate(X, R, BEST, dir_precedence(pop, order_mode, order), F, K)[0]


def _w(w1, w2, w3, w4):
    return X[w1] + 0.5 * F * (X[w1] - X[w2] + X[w3] - X[w4])


def test_rand_2_dir_readings_of_f():
    """optimiser.dir_order: each reading of "f(w1) < f(w2)" orders the pairs (1, 2), (3, 4) as
    worked out by hand (reading note 18)."""
    feas = [True] * 5
    # J: 1 and 2 mutually non-dominated; 4 dominates 3
    J = [[9, 9], [1.0, 5.0], [2.0, 1.0], [3.0, 3.0], [2.0, 2.0]]
    viol = [0.0] * 5
    # the order of the draw: no reordering at all
    np.testing.assert_allclose(_rand2dir_row0("draw", J, viol, feas), _w(1, 2, 3, 4))
    # Algorithm 2's rules: (1, 2) incomparable -> the draw's order; 4 dominates 3 -> swapped
    np.testing.assert_allclose(_rand2dir_row0("feasibility_rules", J, viol, feas), _w(1, 2, 4, 3))
    # infeasible members: feasible first, then the smaller violation
    np.testing.assert_allclose(_rand2dir_row0("feasibility_rules", J, [0, 0.5, 0, 0.2, 0.1],
                                              [True, False, True, False, False]), _w(2, 1, 4, 3))
    # ranking: the rank positions (row 4 best, row 0 worst), whatever J says
    np.testing.assert_allclose(_rand2dir_row0("ranking", J, viol, feas), _w(2, 1, 4, 3))
    # Pareto rank then crowding: fronts {1, 2, 4} and {3} (4 dominates 3); in front 0 the
    # extremes 1 and 2 tie at infinite crowding -> the draw's order
    np.testing.assert_allclose(_rand2dir_row0("pareto_crowding", J, viol, feas), _w(1, 2, 4, 3))
    # ... and with 1 inside its front {0, 1, 2} (crowding 2 against the extreme 2's infinity), 2
    # goes first; 4 (front 1) before 3 (front 2, dominated by 4)
    J2 = [[0.0, 9.0], [1.0, 5.0], [2.0, 1.0], [3.0, 3.0], [2.5, 2.5]]
    np.testing.assert_allclose(_rand2dir_row0("pareto_crowding", J2, viol, feas), _w(2, 1, 4, 3))
