"""decision.set (reading notes 7, 12) and memory.enabled on a constructed window.

The memory holds M = (0.1, 0.1) (x0 = 0.5); the optimiser (no generations) hands back a last
population of two feasible members P1 = (0.5, 1.0), P2 = (1.0, 0.5), both dominated by M. From the
archive the decision maker must return M; from the population, by hand (DC eq. 27, nadir (1, 1)):
L_p(P1) = sqrt(0.4^2 + 0.2^2) = 0.447 < L_p(P2) = sqrt(0.8^2 + 0.1^2) = 0.806, so P1. With the
memory off there is no archive: the population's choice whatever decision.set says.
"""
import numpy as np
import pytest

from motorde.core.problem import Population
from motorde.families.dc_motor.online import solve_window
from tests.helpers import RecordingOptimiser, TableProblem, member_rows, memory_of, online_settings

M_J = [0.1, 0.1]
LAST_J = np.array([[0.5, 1.0], [1.0, 0.5]])


def _jfun(X):
    J = np.tile(M_J, (X.shape[0], 1))
    return J


def _last_population():
    X = member_rows([0.2, 0.7])
    return Population(X, LAST_J.copy(), np.zeros((2, 1)) - 1.0, np.zeros(2), np.ones(2, bool))


@pytest.mark.parametrize("memory_on", [True, False])
@pytest.mark.parametrize("where", ["archive", "population"])
def test_decision_set(where, memory_on):
    problem = TableProblem(_jfun)
    mem = memory_of(problem, member_rows([0.5])) if memory_on else None
    out = solve_window(problem, RecordingOptimiser(replace=_last_population()), mem, member_rows([0.5])[0],
                       np.random.default_rng(0), online_settings(NP=6, memory=memory_on, decision_set=where))
    if where == "archive" and memory_on:
        assert out.chosen[0] == 0.5 and np.array_equal(out.chosen_J, M_J)
        assert len(out.front) == 1                   # the front shown is the memory
    else:
        assert out.chosen[0] == 0.2 and np.array_equal(out.chosen_J, LAST_J[0])
    assert (out.memory is not None) == memory_on
