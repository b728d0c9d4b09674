"""NSGA-II building blocks against Deb et al. 2002 and hand-computed cases."""
from __future__ import annotations

import numpy as np
import pytest

from motorde.core.problem import Population, evaluate_population
from motorde.optimisers.nsga2 import (NSGA2Settings, constrained_rank, crowding_distance, nsga2_optimise,
                                      polynomial_mutation, sbx, survive, tournament)
from motorde.problems.benchmarks import make_problem


def _pop(J, violation=None):
    J = np.asarray(J, float)
    v = np.zeros(len(J)) if violation is None else np.asarray(violation, float)
    return Population(np.zeros((len(J), 1)), J, np.zeros((len(J), 0)), v, v == 0)


def test_crowding_distance_hand_computed():
    # one front on a line: extremes infinite; interior (f_next - f_prev)/range summed over objectives
    J = np.array([[0.0, 4.0], [1.0, 3.0], [3.0, 1.0], [4.0, 0.0]])
    d = crowding_distance(J, np.zeros(4, dtype=int))
    assert np.isinf(d[0]) and np.isinf(d[3])
    assert d[1] == pytest.approx(3 / 4 + 3 / 4)
    assert d[2] == pytest.approx(3 / 4 + 3 / 4)


def test_crowding_distance_is_per_front():
    J = np.array([[0.0, 1.0], [1.0, 0.0], [0.5, 0.5], [2.0, 2.0]])
    rank = np.array([0, 0, 0, 1])
    d = crowding_distance(J, rank)
    assert np.isinf(d[3])                 # a front of one member is all extreme
    assert d[2] == pytest.approx(2.0)     # (1-0)/1 + (1-0)/1


def test_constraint_domination_ranks_feasible_first_then_by_violation():
    pop = _pop([[5.0, 5.0], [0.0, 0.0], [1.0, 2.0], [2.0, 1.0], [0.0, 0.0]], [0, 2.0, 0, 0, 0.5])
    rank = constrained_rank(pop)
    # feasible: (1,2) and (2,1) non-dominated -> 0, (5,5) -> 1; infeasible after, smaller violation first
    assert rank.tolist() == [1, 3, 0, 0, 2]


def test_survival_keeps_best_fronts_and_extremes():
    pop = _pop([[0, 3], [1, 2], [1.1, 1.9], [3, 0], [4, 4], [5, 5]])
    kept, rank, _ = survive(pop, 3, np.random.default_rng(0))
    # front 0 has 4 members; the cut keeps the two extremes (infinite crowding) plus the least
    # crowded interior point. Ranges are 3 and 3. (1, 2): neighbours 0 and 1.1 in f1, 1.9 and 3 in
    # f2, distance 1.1/3 + 1.1/3 = 0.733; (1.1, 1.9): neighbours 1 and 3 in f1, 0 and 2 in f2,
    # 2/3 + 2/3 = 1.333. No tie: (1.1, 1.9) stays.
    rows = {tuple(r) for r in kept.J}
    assert rows == {(0, 3), (3, 0), (1.1, 1.9)}
    assert (rank == 0).all()


def test_tournament_prefers_lower_rank_then_crowding():
    # with two members every tournament is 0 vs 1 (competitors are permutations)
    w = tournament(np.array([0, 1]), np.array([0.1, 5.0]), 50, np.random.default_rng(1))
    assert (w == 0).all()
    w = tournament(np.array([0, 0]), np.array([0.1, 5.0]), 50, np.random.default_rng(2))
    assert (w == 1).all()
    w = tournament(np.array([0, 0]), np.array([1.0, 1.0]), 4000, np.random.default_rng(3))
    assert np.mean(w == 0) == pytest.approx(0.5, abs=0.03)  # complete tie: fair coin


def test_rules_tournament_follows_the_papers_feasibility_rules():
    """constraint_handling feasibility_rules: two competitors compared by Sec. III.B.2's rules,
    rank and crowding not consulted (with two members every tournament is 0 vs 1)."""
    from motorde.optimisers.nsga2 import rules_tournament

    def pop(J, v):
        v = np.asarray(v, float)
        return Population(np.zeros((2, 1)), np.asarray(J, float), np.zeros((2, 0)), v, v == 0)

    r = np.random.default_rng(4)
    assert (rules_tournament(pop([[1, 1], [0, 0]], [0, 0]), 40, r) == 1).all()        # 1 dominates 0
    assert (rules_tournament(pop([[9, 9], [0, 0]], [0, 0.5]), 40, r) == 0).all()      # feasible first
    assert (rules_tournament(pop([[0, 0], [9, 9]], [0.7, 0.2]), 40, r) == 1).all()    # smaller violation
    w = rules_tournament(pop([[0, 1], [1, 0]], [0, 0]), 4000, r)                       # incomparable: coin
    assert np.mean(w == 0) == pytest.approx(0.5, abs=0.03)
    # the same draws as the crowded tournament: the same competitors on the same stream
    g1, g2 = np.random.default_rng(5), np.random.default_rng(5)
    p5 = Population(np.zeros((5, 1)), np.zeros((5, 2)), np.zeros((5, 0)), np.zeros(5), np.ones(5, bool))
    rules_tournament(p5, 7, g1)
    tournament(np.zeros(5, int), np.zeros(5), 7, g2)
    assert g1.random() == g2.random()


def test_sbx_children_stay_in_bounds_and_preserve_mean():
    rng = np.random.default_rng(3)
    lo, hi = np.zeros(5), np.ones(5)
    P1, P2 = rng.random((4000, 5)), rng.random((4000, 5))
    C1, C2 = sbx(P1, P2, lo, hi, 20.0, 1.0, 1.0, rng)
    assert ((C1 >= 0) & (C1 <= 1) & (C2 >= 0) & (C2 <= 1)).all()
    # unbounded SBX keeps the parents' midpoint; near the bounds the bounded form shrinks the
    # spread, so only check well inside the box, where it is exact
    inner = (np.minimum(P1, P2) > 0.3) & (np.maximum(P1, P2) < 0.7) & (np.abs(P1 - P2) < 0.05)
    assert np.allclose((C1 + C2)[inner], (P1 + P2)[inner], atol=1e-3)


def test_sbx_spread_factor_distribution():
    # unbounded SBX: beta = |c2 - c1| / |p2 - p1|, P(beta <= 1) = 1/2 (Deb & Agrawal 1995)
    rng = np.random.default_rng(4)
    n = 20000
    P1, P2 = np.full((n, 1), 0.49), np.full((n, 1), 0.51)
    C1, C2 = sbx(P1, P2, np.array([-1e6]), np.array([1e6]), 20.0, 1.0, 1.0, rng)
    beta = np.abs(C2 - C1)[:, 0] / 0.02
    assert np.mean(beta <= 1.0) == pytest.approx(0.5, abs=0.015)


def test_polynomial_mutation_rate_and_bounds():
    rng = np.random.default_rng(5)
    X = rng.random((2000, 30))
    Y = polynomial_mutation(X, np.zeros(30), np.ones(30), 20.0, 1 / 30, rng)
    assert ((Y >= 0) & (Y <= 1)).all()
    assert np.mean(Y != X) == pytest.approx(1 / 30, rel=0.1)


def test_budget_is_np_per_generation():
    problem = make_problem("zdt1", 10)
    rng = np.random.default_rng(6)
    pop = evaluate_population(problem, rng.random((20, 10)))
    nsga2_optimise(problem, pop, None, rng, NSGA2Settings(NP=20, G_max=7))
    assert problem.n_evaluations == 20 + 7 * 20



def test_nsga2_converges_on_zdt1():
    # theory: the Pareto set has x_2..n = 0, i.e. g = 1; after 10,000 evaluations most of the
    # population should be close to it
    problem = make_problem("zdt1", 30)
    rng = np.random.default_rng(8)
    pop = evaluate_population(problem, rng.random((100, 30)))
    pop, _ = nsga2_optimise(problem, pop, None, rng, NSGA2Settings(NP=100, G_max=99))
    g = 1 + 9 * pop.X[:, 1:].mean(axis=1)
    assert np.median(g) < 1.1
