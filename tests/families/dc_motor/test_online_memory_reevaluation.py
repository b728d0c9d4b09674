"""Reading note 6 on a constructed window: re-evaluating the memory changes the L_p choice.

Two memory members A (x0 = 0) and B (x0 = 1) carry J from the previous window, A = (1, 2) and
B = (2, 1). By hand (DC eq. 27, w = (0.8, 0.2), eta = 2, nadir (2, 2)): L_p(A) = sqrt(0.4^2 +
0.2^2) = 0.447 < L_p(B) = sqrt(0.8^2 + 0.1^2) = 0.806, so on the stale values A is chosen. On
the new window J = (3 - 2 x0) for both objectives: A = (3, 3) is dominated by B = (1, 1), so
with re-evaluation A leaves the memory and B is chosen; without it the stale J stay (the
re-evaluated copies are duplicates of the stored members and are dropped) and A is chosen.
"""
import numpy as np
import pytest

from motorde.families.dc_motor.online import solve_window
from tests.helpers import RecordingOptimiser, TableProblem, member_rows, memory_of, online_settings


def _new_window(X):
    j = 3.0 - 2.0 * X[:, 0]
    return np.stack([j, j], axis=1)


@pytest.mark.parametrize("reevaluate", [True, False])
def test_reevaluation_decides_which_stale_member_is_chosen(reevaluate):
    problem = TableProblem(_new_window)
    X = member_rows([0.0, 1.0])
    memory = memory_of(problem, X, J=[[1.0, 2.0], [2.0, 1.0]])
    out = solve_window(problem, RecordingOptimiser(), memory, np.zeros(6), np.random.default_rng(0),
                       online_settings(NP=6, reevaluate=reevaluate))
    if reevaluate:
        assert out.chosen[0] == 1.0 and np.array_equal(out.chosen_J, [1.0, 1.0])
        assert len(out.memory) == 1 and out.n_start == 1        # A dropped, dominated on the new window
    else:
        assert out.chosen[0] == 0.0 and np.array_equal(out.chosen_J, [1.0, 2.0])
        assert np.array_equal(out.memory.J, [[1.0, 2.0], [2.0, 1.0]])   # still the stale values


def test_reevaluation_drops_members_that_became_infeasible():
    problem = TableProblem(_new_window)
    X = member_rows([0.2, 0.8])
    X[0, 1] = 0.5                      # g = 0.5 > 0 on the new window
    memory = memory_of(problem, X, J=[[1.0, 2.0], [2.0, 1.0]])
    out = solve_window(problem, RecordingOptimiser(), memory, np.zeros(6), np.random.default_rng(0),
                       online_settings(NP=6))
    assert out.n_start == 1 and out.chosen[0] == 0.8
