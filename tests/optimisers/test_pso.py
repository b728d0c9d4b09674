"""Constricted multi-objective PSO: update rule, leader mechanism, budget, determinism."""
from __future__ import annotations

import numpy as np
import pytest

from motorde.core.problem import Evaluation, Population, evaluate_population
from motorde.optimisers.pso import (PSOSettings, better_by_feasibility, choose_leaders, pso_optimise,
                                    truncate_by_crowding)
from motorde.problems.benchmarks import make_problem


def _pop(J, violation):
    J = np.asarray(J, float)
    v = np.asarray(violation, float)
    return Population(np.arange(len(J), dtype=float)[:, None], J, np.zeros((len(J), 0)), v, v == 0)


def test_personal_best_feasibility_rules():
    old = _pop([[1, 1], [1, 1], [1, 1], [0, 0], [0, 0]], [0, 0, 0, 1.0, 1.0])
    new = _pop([[0, 0], [2, 2], [5, 5], [9, 9], [0, 0]], [0, 0, 1.0, 0, 2.0])
    take = better_by_feasibility(new, old, np.random.default_rng(0))
    # dominates -> take; dominated -> keep; infeasible vs feasible -> keep;
    # feasible vs infeasible -> take; larger violation -> keep
    assert take.tolist() == [True, False, False, True, False]


def test_non_dominated_personal_best_replaced_half_the_time():
    n = 4000
    old = _pop(np.tile([[0.0, 1.0]], (n, 1)), np.zeros(n))
    new = _pop(np.tile([[1.0, 0.0]], (n, 1)), np.zeros(n))
    take = better_by_feasibility(new, old, np.random.default_rng(1))
    assert take.mean() == pytest.approx(0.5, abs=0.03)


def test_leader_is_least_crowded_or_least_violating():
    # crowding of this front: extremes inf, (1, 2) 0.7, (1.05, 1.95) 1.33; a binary tournament
    # (with replacement) returns an extreme unless both competitors are interior: P = 3/4
    leaders = _pop([[0, 3], [1, 2], [1.05, 1.95], [3, 0]], np.zeros(4))
    pbest = _pop(np.zeros((4000, 2)), np.ones(4000))
    L = choose_leaders(leaders, pbest, np.random.default_rng(2))[:, 0]
    assert np.mean(np.isin(L, [0.0, 3.0])) == pytest.approx(0.75, abs=0.03)
    assert np.mean(L == 2.0) == pytest.approx(0.25 - 1 / 16, abs=0.03)  # beats 1, ties itself
    # no feasible leader yet: half the pbests have violation 1, half 2; the tournament returns
    # a violation-1 pbest unless both competitors have violation 2: P = 3/4
    v = np.r_[np.ones(2000), 2 * np.ones(2000)]
    L2 = choose_leaders(Population.empty(1, 2, 0), _pop(np.zeros((4000, 2)), v), np.random.default_rng(3))[:, 0]
    assert np.mean(L2 < 2000) == pytest.approx(0.75, abs=0.03)


def test_constrained_domination_keeps_a_non_dominated_personal_best():
    """constraint_handling constrained_domination: replaced only when dominated (Deb), where the
    feasibility rules flip a coin; the other cases as the rules."""
    n = 400
    old = _pop(np.tile([[0.0, 1.0]], (n, 1)), np.zeros(n))
    new = _pop(np.tile([[1.0, 0.0]], (n, 1)), np.zeros(n))
    assert not better_by_feasibility(new, old, np.random.default_rng(1), "constrained_domination").any()
    old = _pop([[1, 1], [1, 1], [1, 1], [0, 0], [0, 0]], [0, 0, 0, 1.0, 1.0])
    new = _pop([[0, 0], [2, 2], [5, 5], [9, 9], [0, 0]], [0, 0, 1.0, 0, 2.0])
    take = better_by_feasibility(new, old, np.random.default_rng(0), "constrained_domination")
    assert take.tolist() == [True, False, False, True, False]


def test_ring_and_best_leaders_by_hand():
    from motorde.optimisers.pso import best_leaders, inertia_weight, local_leaders, ring

    assert ring(5).tolist() == [[4, 0, 1], [0, 1, 2], [1, 2, 3], [2, 3, 4], [3, 4, 0]]
    # 0 dominated by 1; 2 and 3 feasible and incomparable; 4 infeasible
    pb = _pop([[2, 2], [1, 1], [0, 3], [3, 0], [0, 0]], [0, 0, 0, 0, 1.0])
    s = PSOSettings(NP=5, G_max=3, ranking="j1", topology="ring", leader="best")
    # leader best by J1 (feasible first): the ring's lowest J1 among its feasible members
    # rings {4,0,1}: 1 (J1 1); {0,1,2}: 2 (J1 0); {1,2,3}: 2; {2,3,4}: 2 (4 infeasible); {3,4,0}: 0 (J1 2 < 3)
    assert best_leaders(pb, s).tolist() == [1, 2, 2, 2, 0]
    assert best_leaders(pb, PSOSettings(NP=5, G_max=3, ranking="j1", leader="best")).tolist() == [2] * 5
    # ring + archive: the non-dominated of each neighbourhood, one drawn per particle
    r = np.random.default_rng(7)
    picks = np.array([local_leaders(pb, r) for _ in range(600)])
    assert set(picks[:, 0]) == {1}              # {4, 0, 1}: 1 dominates 0 and is feasible
    assert set(picks[:, 2]) == {1, 2, 3}        # {1, 2, 3}: mutually non-dominated, each ~1/3
    assert np.mean(picks[:, 2] == 2) == pytest.approx(1 / 3, abs=0.06)
    assert set(picks[:, 3]) == {2, 3}           # {2, 3, 4}: 4 infeasible
    # the inertia weight falls linearly from w_start to w_end over the generations
    si = PSOSettings(NP=5, G_max=5, form="inertia", w_start=0.9, w_end=0.4)
    assert [inertia_weight(g, si) for g in range(5)] == pytest.approx([0.9, 0.775, 0.65, 0.525, 0.4])


def test_truncation_keeps_extremes():
    f1 = np.linspace(0, 1, 50)
    front = _pop(np.column_stack([f1, 1 - f1]), np.zeros(50))
    kept = truncate_by_crowding(front, 10)
    assert len(kept) == 10 and {0.0, 1.0} <= set(kept.J[:, 0].tolist())


class _Sphere:
    """One objective duplicated: the swarm must contract onto the optimum x = 0.3."""

    n_var, n_obj = 3, 2
    lower, upper = np.zeros(3), np.ones(3)
    constraint_groups = np.zeros(0, dtype=int)
    constraint_scale = np.ones(0)
    n_evaluations = 0

    def evaluate(self, X):
        self.n_evaluations += len(X)
        f = ((X - 0.3) ** 2).sum(axis=1)
        return Evaluation(np.column_stack([f, f]), np.zeros((len(X), 0)))


def test_constricted_swarm_converges_and_respects_budget():
    problem = _Sphere()
    rng = np.random.default_rng(4)
    pop = evaluate_population(problem, rng.random((20, 3)))
    pbest, _ = pso_optimise(problem, pop, None, rng, PSOSettings(NP=20, G_max=100))
    assert problem.n_evaluations == 20 + 100 * 20
    assert pbest.J[:, 0].min() < 1e-8
    assert ((pbest.X >= 0) & (pbest.X <= 1)).all()


def test_pso_finds_feasible_region_of_srn():
    problem = make_problem("srn")
    rng = np.random.default_rng(5)
    pop = evaluate_population(problem, -20 + 40 * rng.random((30, 2)), "magnitude")
    pbest, arch = pso_optimise(problem, pop, Population.empty(2, 2, 2), rng,
                               PSOSettings(NP=30, G_max=40, violation_measure="magnitude"))
    assert pbest.feasible.all() and len(arch) > 10
