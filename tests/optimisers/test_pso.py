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
