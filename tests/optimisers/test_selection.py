"""Algorithm 2: Pareto dominance plus feasibility rules between parent and child."""
import numpy as np

from motorde.core.problem import Population
from motorde.optimisers.selection import child_survives


def pop(J, viol):
    J = np.asarray(J, float)
    viol = np.asarray(viol, float)
    n = len(J)
    return Population(np.zeros((n, 1)), J, np.zeros((n, 1)), viol, viol == 0)


def test_dominating_child_replaces_and_dominated_child_does_not():
    parent = pop([[1, 1], [1, 1]], [0, 0])
    child = pop([[0.5, 1], [2, 1]], [0, 0])
    take = child_survives(parent, child, np.random.default_rng(0))
    assert take.tolist() == [True, False]


def test_nondominated_pair_is_a_fair_coin():
    n = 20000
    parent = pop(np.tile([1.0, 0.0], (n, 1)), np.zeros(n))
    child = pop(np.tile([0.0, 1.0], (n, 1)), np.zeros(n))
    frac = child_survives(parent, child, np.random.default_rng(1)).mean()
    assert abs(frac - 0.5) < 4 * np.sqrt(0.25 / n)


def test_tie_rule_parent_keeps_parent():
    parent = pop([[1.0, 0.0]] * 50, [0] * 50)
    child = pop([[0.0, 1.0]] * 50, [0] * 50)
    assert not child_survives(parent, child, np.random.default_rng(2), tie_rule="parent").any()
    assert child_survives(parent, child, np.random.default_rng(2), tie_rule="child").all()


def test_feasible_beats_infeasible_whatever_the_objectives():
    parent = pop([[9, 9], [0, 0]], [0, 1])
    child = pop([[0, 0], [9, 9]], [2, 0])
    take = child_survives(parent, child, np.random.default_rng(3))
    assert take.tolist() == [False, True]


def test_both_infeasible_smaller_violation_wins_ties_go_to_child():
    parent = pop([[0, 0], [0, 0], [0, 0]], [1, 3, 2])
    child = pop([[0, 0], [0, 0], [0, 0]], [2, 1, 2])
    take = child_survives(parent, child, np.random.default_rng(4))
    # line 14: keep the parent only if its violation is strictly smaller
    assert take.tolist() == [False, True, True]


def test_j1_survival_ignores_j2():
    parent = pop([[1.0, 0.0]], [0])
    child = pop([[0.9, 100.0]], [0])
    assert child_survives(parent, child, np.random.default_rng(5), survival="j1").tolist() == [True]


def test_coin_stream_does_not_depend_on_outcomes():
    # The same rng state must be consumed whatever the comparisons give.
    a, b = np.random.default_rng(6), np.random.default_rng(6)
    child_survives(pop([[1, 1]] * 5, [0] * 5), pop([[0, 0]] * 5, [0] * 5), a)
    child_survives(pop([[0, 1]] * 5, [1] * 5), pop([[1, 0]] * 5, [0] * 5), b)
    assert a.random() == b.random()
