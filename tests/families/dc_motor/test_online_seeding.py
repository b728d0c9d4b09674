"""The induced initial population of ``online.solve_window`` (Sec. III.B.4, Algorithm 1 lines 8-11).

A memory of 20 members on the front J = (t, 1 - t), t = i/19, stored in a shuffled order. With
NP = 25 at most floor(NP/2) = 12 come from the memory, "the best compromises ... by L_p". By hand
(w = (0.8, 0.2), eta = 2, nadir (1, 1)): L_p(t)^2 = 0.64 t^2 + 0.04 (1 - t)^2, a parabola with
its minimum at t = 0.04 / 0.68 = 1/17, so L_p grows with |t - 1/17| and the 12 best are
i = 0..11 (i = 0 sits 0.059 from the minimum, i = 12 0.57). They enter in memory order; the other
13 rows are uniform in the box. The numba kernel (``induced_population``) must pick the same rows.
"""
import numpy as np
import pytest

from motorde.families.dc_motor.online import solve_window
from motorde.kernels import dc_kernels as K
from tests.helpers import RecordingOptimiser, TableProblem, member_rows, memory_of, online_settings

ORDER = np.random.default_rng(42).permutation(20)      # memory position -> i


def _front(X):
    return np.stack([X[:, 0], 1.0 - X[:, 0]], axis=1)


def _memory20(problem):
    return memory_of(problem, member_rows(ORDER / 19.0))


def test_half_of_NP_from_a_memory_of_20_chosen_by_lp():
    problem = TableProblem(_front)
    opt = RecordingOptimiser()
    solve_window(problem, opt, _memory20(problem), np.zeros(6), np.random.default_rng(1), online_settings())
    X0 = opt.initial.X
    expected = member_rows(ORDER[ORDER <= 11] / 19.0)     # i <= 11, in memory order
    assert np.array_equal(X0[:12], expected)
    assert (X0[12:, 1] < 1.0).all() and not opt.initial.feasible[12:].any()   # the rest are random


def test_kernel_picks_the_same_seeds():
    problem = TableProblem(_front)
    mem = _memory20(problem)
    X = np.empty((25, 6))
    aX, aJ = np.ascontiguousarray(mem.X), np.ascontiguousarray(mem.J)
    K.induced_population(np.random.default_rng(1), X, aX, aJ, 20, True, np.zeros(6), 12, np.zeros(6),
                         np.ones(6), 0.8, 0.2, 2.0)
    assert np.array_equal(X[:12], member_rows(ORDER[ORDER <= 11] / 19.0))


def test_a_small_memory_seeds_all_its_members():
    problem = TableProblem(_front)
    opt = RecordingOptimiser()
    mem = memory_of(problem, member_rows([0.1, 0.5, 0.9]))
    solve_window(problem, opt, mem, np.zeros(6), np.random.default_rng(1), online_settings())
    assert np.array_equal(opt.initial.X[:3], mem.X) and (opt.initial.X[3:, 1] < 1.0).all()


@pytest.mark.parametrize("carry", ["previous", "none"])
def test_without_memory_the_previous_choice_or_nothing_carries_over(carry):
    # memory.seed_previous filtered / raw hand over a vector (dc_motor picks which); none hands
    # over None: then all NP rows are uniform draws, the first NP x 6 numbers of the stream
    problem = TableProblem(_front)
    opt = RecordingOptimiser()
    previous = member_rows([0.3])[0]
    solve_window(problem, opt, None, previous if carry == "previous" else None, np.random.default_rng(5),
                 online_settings(memory=False, decision_set="population"))
    draws = np.random.default_rng(5).random((25, 6))
    X0 = opt.initial.X
    if carry == "previous":
        assert np.array_equal(X0[0], previous) and np.array_equal(X0[1:], draws[:24])
    else:
        assert np.array_equal(X0, draws)
    # the kernel: a (6,) previous is row 0, a (0,) one (SEEDPREV_NONE) seeds nothing
    X = np.empty((25, 6))
    K.induced_population(np.random.default_rng(5), X, np.empty((0, 6)), np.empty((0, 2)), 0, False,
                         previous if carry == "previous" else np.empty(0), 12, np.zeros(6), np.ones(6),
                         0.8, 0.2, 2.0)
    assert np.array_equal(X, X0)
