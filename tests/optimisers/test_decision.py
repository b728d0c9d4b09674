"""The L_p compromise of eq. (27) and the lowest-J1 choice."""
import numpy as np
import pytest

from motorde.core.problem import Population
from motorde.optimisers.decision import choose, lp_distance, rank_positions


def test_lp_by_hand():
    J = np.array([[1.0, 4.0], [2.0, 2.0], [4.0, 1.0]])
    # J_max = (4, 4), J* = 0: normalised (0.25, 1), (0.5, 0.5), (1, 0.25)
    w = np.array([0.8, 0.2])
    expected = [np.hypot(0.8 * 0.25, 0.2 * 1.0), np.hypot(0.8 * 0.5, 0.2 * 0.5), np.hypot(0.8, 0.2 * 0.25)]
    np.testing.assert_allclose(lp_distance(J, w, 2.0), expected)


def test_lp_eta_one_is_weighted_sum():
    J = np.array([[1.0, 3.0], [3.0, 1.0]])
    np.testing.assert_allclose(lp_distance(J, np.array([0.5, 0.5]), 1.0), [0.5 * (1 / 3 + 1), 0.5 * (1 + 1 / 3)])


def test_zero_range_objective_contributes_nothing():
    J = np.array([[0.0, 1.0], [0.0, 2.0]])
    np.testing.assert_allclose(lp_distance(J, np.array([0.8, 0.2]), 2.0), [0.1, 0.2])


def pop(J, feas):
    J = np.asarray(J, float)
    n = len(J)
    return Population(np.arange(n, dtype=float)[:, None], J, np.zeros((n, 1)),
                      np.where(feas, 0.0, 1.0), np.asarray(feas))


def test_choose_lp_prefers_weighted_compromise():
    P = pop([[1.0, 4.0], [2.0, 2.0], [4.0, 1.0]], [True] * 3)
    assert choose(P, "lp", np.array([0.8, 0.2]), 2.0) == 0   # J1 weighted 4x more
    assert choose(P, "lp", np.array([0.5, 0.5]), 2.0) == 1


def test_choose_ignores_infeasible_and_min_j1():
    P = pop([[0.1, 0.1], [2.0, 2.0], [1.0, 9.0]], [False, True, True])
    assert choose(P, "min_j1", np.array([0.8, 0.2]), 2.0) == 2
    # L_p over the feasible pair only, J_max = (2, 9): (2,2) -> (1, 2/9), d = sqrt(0.8^2 + (0.2*2/9)^2)
    # = 0.801; (1,9) -> (0.5, 1), d = sqrt(0.4^2 + 0.2^2) = 0.447. The infeasible (0.1, 0.1) would win
    # if it were counted.
    assert choose(P, "lp", np.array([0.8, 0.2]), 2.0) == 2
    assert choose(pop([[1, 1], [0, 0]], [False, False]), "lp", np.array([0.8, 0.2]), 2.0) == 1


# --- the ranking reading (note 10) ---
# optimiser.ranking (reading note 10): which member is "best" and the order rand/2/dir uses.
#
# Feasible members A = (0.95, 1.0), B = (0.96, 0.0), C = (1.0, 0.5); infeasible D (violation 0.05)
# and E (0.1). By hand, DC eq. 27 with w = (0.8, 0.2), eta = 2 and the nadir (1.0, 1.0) of the
# feasible members: L_p(A) = sqrt(0.76^2 + 0.2^2) = 0.786, L_p(B) = 0.768, L_p(C) = sqrt(0.8^2 +
# 0.1^2) = 0.806. lp: B, A, C, then the infeasible by violation D, E; j1: A, B, C, D, E.
J = np.array([[0.95, 1.0], [0.96, 0.0], [1.0, 0.5], [0.1, 0.1], [0.2, 0.2]])
VIOL = np.array([0.0, 0.0, 0.0, 0.05, 0.1])
POP = Population(np.zeros((5, 6)), J, np.zeros((5, 1)), VIOL, VIOL == 0.0)


@pytest.mark.parametrize("mode,order", [("lp", [1, 0, 2, 3, 4]), ("j1", [0, 1, 2, 3, 4])])
def test_rank_order(mode, order):
    pos = rank_positions(POP, mode, np.array([0.8, 0.2]), 2.0)
    assert list(np.argsort(pos)) == order
