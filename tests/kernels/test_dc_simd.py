"""The window's objectives in lockstep (``evaluate_window_simd``, the whole run's) against the
candidate loop (``evaluate_window``): the same floats.

Both run the same operations in the same order per candidate, only interleaved differently
(CHUNK candidates in lockstep), so the comparison is bit for bit (``np.array_equal``), not to a
tolerance. The constraints and the violation: test_dc_simd_constraints.py.
"""
import numpy as np
import pytest

from motorde.kernels import dc as K

LOWER = np.array([0.0, 0.0, 0.0, 0.0, 0.0, -150.0])
UPPER = np.array([2.0, 1200.0, 5.0, 100.0, 10.0, 150.0])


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
    for name in ("scalar", "simd"):
        J, G, v, f = np.empty((n_rows, 2)), np.empty((n_rows, 14)), np.empty(n_rows), np.empty(n_rows, bool)
        args = (P, n_rows, x_start, u, x_meas, wq, 0.005, x_start, 29.9, np.ones(6), np.ones(6), True, 0.5, 34524.0,
                368.0, 52.35, -1.0, K.ACC_MODEL, LOWER, UPPER, 0.0, 36.0, K.VM_MAGNITUDE, np.ones(14), False,
                np.empty((0, 3)), np.empty(0), np.empty((0, 6)), J, G, v, f)
        if name == "scalar":
            K.evaluate_window(*args)
        else:
            K.evaluate_window_simd(np.empty(K.SIMD_BUFFER), *args)
        out[name] = (J, G, v, f)
    for a, b in zip(out["scalar"], out["simd"]):
        assert np.array_equal(a, b, equal_nan=True)
    assert np.isfinite(out["simd"][0][0]).all()
