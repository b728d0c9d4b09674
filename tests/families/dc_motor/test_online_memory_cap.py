"""memory.cap and memory.nds_count (the mean_nds readings of issue 11) on constructed windows.

Cap: the memory of 20 on J = (t, 1 - t) of test_online_seeding, capped at 5, keeps its 5 L_p-best
members; by hand (L_p grows with |t - 1/17|, see there) i = 0..4, in memory order. The numba
``cap_memory`` keeps the same members. nds_count start: the memory the window started from,
after re-evaluation (here all 20 survive it: the new window gives the same J).
"""
import numpy as np
import pytest

from motorde.core.schema import resolve
from motorde.families.dc_motor import loop as dc_motor
from motorde.families.dc_motor.online import solve_window
from motorde.kernels import dc_kernels as K
from tests.helpers import RecordingOptimiser, TableProblem, member_rows, memory_of, online_settings

ORDER = np.random.default_rng(42).permutation(20)


def _front(X):
    return np.stack([X[:, 0], 1.0 - X[:, 0]], axis=1)


@pytest.mark.parametrize("cap", [0, 5])
def test_cap_keeps_the_lp_best_members(cap):
    problem = TableProblem(_front)
    mem = memory_of(problem, member_rows(ORDER / 19.0))
    out = solve_window(problem, RecordingOptimiser(), mem, np.zeros(6), np.random.default_rng(1),
                       online_settings(cap=cap))
    assert out.n_start == 20
    if cap == 0:
        assert np.array_equal(out.memory.X, mem.X)
    else:
        expected = member_rows(ORDER[ORDER <= 4] / 19.0)
        assert np.array_equal(out.memory.X, expected) and np.array_equal(out.front.X, expected)
        aX, aJ = mem.X.copy(), mem.J.copy()
        na = K.cap_memory(aX, aJ, 20, cap, 0.8, 0.2, 2.0)
        assert na == 5 and np.array_equal(aX[:na], expected)


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_nds_count_start_is_the_memory_carried_in(engine):
    # start counts the memory after re-evaluation: 0 at the first window (empty memory), and
    # never more than the previous window's memory at its end (re-evaluation only removes)
    over = {"plant": {"t_final": 0.1}, "optimiser": {"NP": 8, "G_max": 5, "engine": engine}}
    v = {"name": "current-to-rand/1", "F": 0.5, "K": 0.4}
    end = dc_motor.closed_loop(resolve(dc_motor.SCHEMA, over), "mde", v, 0, 3).arrays["window_n_front"]
    over["memory"] = {"nds_count": "start"}
    start = dc_motor.closed_loop(resolve(dc_motor.SCHEMA, over), "mde", v, 0, 3).arrays["window_n_front"]
    assert start[0] == 0 and end[0] > 0
    assert (start[1:] <= end[:-1]).all() and (start[1:] > 0).all()
    assert (start[1:] < end[:-1]).any()          # re-evaluation did remove members somewhere
