"""The SIMD DC engine against today's engine (its baseline): the same floats, kernel by kernel.

Both run the same operations in the same order per candidate, only interleaved differently
(8 candidates in lockstep, branch-free index selection, the random stream drawn inline), so
every comparison here is bit for bit (``np.array_equal``), not to a tolerance.
"""
import numpy as np
import pytest

from motorde.families.dc_motor import loop as dm
from motorde.families.dc_motor.fast import fast_closed_loop
from motorde.core.schema import resolve
from motorde.kernels import dc_kernels as K

LOWER = np.array([0.0, 0.0, 0.0, 0.0, 0.0, -150.0])
UPPER = np.array([2.0, 1200.0, 5.0, 100.0, 10.0, 150.0])


@pytest.mark.parametrize("NP", [4, 5, 25, 50, 200])
@pytest.mark.parametrize("k", [2, 3, 4])
def test_branch_free_distinct_indices_equal_the_reference_loop(NP, k):
    if NP < k + 1:
        pytest.skip("needs NP >= k + 1")
    g_ref, g = np.random.Generator(np.random.PCG64(NP * 10 + k)), np.random.Generator(np.random.PCG64(NP * 10 + k))
    st = K.pcg_state(g)
    R_ref, R = np.zeros((NP, 4), np.int64), np.zeros((NP, 4), np.int64)
    for _ in range(5):  # consecutive generations: the stream must also be consumed alike
        K.distinct_indices(g_ref, NP, k, R_ref)
        K.distinct_indices_pcg(st, NP, k, R)
        assert np.array_equal(R[:, :k], R_ref[:, :k])
    K.set_pcg_state(g, st)
    assert g.bit_generator.state == g_ref.bit_generator.state
    assert all(i not in R[i, :k] and len(set(R[i, :k])) == k for i in range(NP))


def _window(seed: int, n: int = 10):
    r = np.random.default_rng(seed)
    x_start = np.array([0.3, 30.0, 1.5]) + r.normal(0, 0.1, 3)
    u = 20.0 + r.normal(0, 3.0, n)
    x_meas = x_start + np.cumsum(r.normal(0, 0.2, (n, 3)), axis=0)
    wq = np.full(n + 1, 0.005)
    wq[0] = 0.0
    return x_start, u, x_meas, wq


@pytest.mark.parametrize("n_rows", [1, 7, 8, 25, 41])
def test_lockstep_objectives_equal_candidate_by_candidate(n_rows):
    x_start, u, x_meas, wq = _window(n_rows)
    span = UPPER - LOWER
    P = LOWER - 0.2 * span + np.random.default_rng(3).random((n_rows, 6)) * 1.4 * span
    if n_rows > 7:
        P[3, 1] = 0.0      # pb2 = 0: u infinite
        P[5, 0] = 1e200    # the model overflows: J inf / NaN
    out = {}
    for name, B in (("scalar", np.empty(0)), ("simd", np.empty(K.SIMD_BUFFER))):
        J, G, v, f = np.empty((n_rows, 2)), np.empty((n_rows, 14)), np.empty(n_rows), np.empty(n_rows, bool)
        K.evaluate_window_into(B, P, n_rows, x_start, u, x_meas, wq, 0.005, x_start, 29.9, np.ones(6), np.ones(6),
                               True, 0.5, 34524.0, 368.0, 52.35, -1.0, K.ACC_MODEL, LOWER, UPPER, 0.0, 36.0,
                               K.VM_MAGNITUDE, np.ones(14), False, np.empty((0, 3)), np.empty(0),
                               np.empty((0, 6)), J, G, v, f)
        out[name] = (J, G, v, f)
    for a, b in zip(out["scalar"], out["simd"]):
        assert np.array_equal(a, b, equal_nan=True)
    assert np.isfinite(out["simd"][0][0]).all()


@pytest.mark.parametrize("variant, options", [
    ({"name": "current-to-rand/1", "F": 0.5, "K": 0.4}, {}),
    ({"name": "rand/2/dir", "F": 0.6}, {"optimiser": {"bounds_handling": "resample", "NP": 13}}),
    ({"name": "best/1/exp", "F": 0.5}, {"optimiser": {"bounds_handling": "reflect", "violation_measure": "count"},
                                         "window": {"constraint_u_over": "window"}}),
    # the constraints' other code paths in lockstep: accelerations from the samples and from the
    # true plant, no DC eq. 28 filter (g1/g2 from the raw candidate), the magnitude over the window
    ({"name": "rand/1/bin", "F": 0.5}, {"controller": {"acceleration": "difference"}, "filter": {"kind": "none"},
                                        "window": {"constraint_u_over": "window"}}),
    ({"name": "current-to-best/1", "F": 0.5, "K": 0.4}, {"controller": {"acceleration": "plant"},
                                                          "window": {"constraint_u": "raw"}}),
    # the memory: only the replaced rows are offered to it when it is re-evaluated (above, the
    # default), every row when it is not, a cap between windows, a coin-free tie rule
    ({"name": "current-to-rand/1", "F": 0.5, "K": 0.4}, {"memory": {"reevaluate": False}}),
    ({"name": "rand/1/exp", "F": 0.7}, {"memory": {"cap": 5}, "optimiser": {"tie_rule": "child"}}),
])
def test_whole_run_equals_the_baseline_engine(variant, options):
    cfg = resolve(dm.SCHEMA, {"plant": {"t_final": 0.3}, **options})
    cfg["optimiser"]["engine"] = "numba"
    base = fast_closed_loop(cfg, "mde", variant, 1, 2017, baseline=True)
    simd = fast_closed_loop(cfg, "mde", variant, 1, 2017)
    assert base.arrays.keys() == simd.arrays.keys()
    for key in base.arrays:
        assert np.array_equal(base.arrays[key], simd.arrays[key], equal_nan=True), key
    same_row = {k: v for k, v in base.row.items() if k != "wall_seconds"}
    assert same_row == {k: v for k, v in simd.row.items() if k != "wall_seconds"}
