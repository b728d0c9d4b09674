"""optimiser.ranking (reading note 10): which member is "best" and the order rand/2/dir uses.

Feasible members A = (0.95, 1.0), B = (0.96, 0.0), C = (1.0, 0.5); infeasible D (violation 0.05)
and E (0.1). By hand, DC eq. 27 with w = (0.8, 0.2), eta = 2 and the nadir (1.0, 1.0) of the
feasible members: L_p(A) = sqrt(0.76^2 + 0.2^2) = 0.786, L_p(B) = 0.768, L_p(C) = sqrt(0.8^2 +
0.1^2) = 0.806. lp: B, A, C, then the infeasible by violation D, E; j1: A, B, C, D, E.
"""
import numpy as np
import pytest

from motorde.core.problem import Population
from motorde.optimisers.decision import rank_positions

J = np.array([[0.95, 1.0], [0.96, 0.0], [1.0, 0.5], [0.1, 0.1], [0.2, 0.2]])
VIOL = np.array([0.0, 0.0, 0.0, 0.05, 0.1])
POP = Population(np.zeros((5, 6)), J, np.zeros((5, 1)), VIOL, VIOL == 0.0)


@pytest.mark.parametrize("mode,order", [("lp", [1, 0, 2, 3, 4]), ("j1", [0, 1, 2, 3, 4])])
def test_rank_order(mode, order):
    pos = rank_positions(POP, mode, np.array([0.8, 0.2]), 2.0)
    assert list(np.argsort(pos)) == order
