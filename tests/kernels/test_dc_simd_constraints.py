"""The window's constraints and violation in lockstep (``evaluate_window_simd``) against the
candidate loop (the baseline, B of size 0): every output bit for bit, on candidates that take
every branch of the candidate loop, in every option that changes its code path.

Branches covered (asserted below, so that a change of the data cannot quietly drop one): feasible
and infeasible candidates, bounds violated from above and below, g1/g2 violated, a zero pb2 or
pb5 (u infinite or NaN), a model that overflows (J inf / NaN), a NaN candidate, a window sample
whose control is not finite; both violation measures, the control over the window on and off,
the DC eq. 28 filter on and off, the three acceleration estimates; row counts that are not a
multiple of the vector width, and more than one chunk (CHUNK = 32).
"""
import numpy as np
import pytest

from motorde.kernels import dc_kernels as K

LOWER = np.array([0.0, 0.0, 0.0, 0.0, 0.0, -150.0])
UPPER = np.array([2.0, 1200.0, 5.0, 100.0, 10.0, 150.0])
SPAN = UPPER - LOWER
U_MIN, U_MAX = 0.0, 36.0
SCALE = np.concatenate([[U_MAX - U_MIN] * 2, SPAN, SPAN])
DT = 0.005
P_NOMINAL = np.array([1.0, 600.0, 2.5, 50.0, 5.0, 0.0])


def _window(seed: int, n: int = 10, bad_sample: bool = False):
    r = np.random.default_rng(seed)
    x_start = np.array([0.3, 30.0, 1.5]) + r.normal(0, 0.1, 3)
    u = 20.0 + r.normal(0, 3.0, n)
    x_meas = x_start + np.cumsum(r.normal(0, 0.2, (n, 3)), axis=0)
    wq = np.full(n + 1, DT)
    wq[0] = 0.0
    xw = np.vstack([x_start, x_meas[:-1]])
    x2pw = np.concatenate([[x_start[1]], xw[:-1, 1]])
    ptw = np.tile(P_NOMINAL, (n, 1)) + r.normal(0, 0.01, (n, 6))
    if bad_sample:
        xw[n // 2, 2] = np.inf   # one sample's control is not finite: u_lo, u_hi NaN
    return x_start, u, x_meas, wq, xw, x2pw, ptw


def _candidates(n_rows: int, seed: int) -> np.ndarray:
    r = np.random.default_rng(seed)
    # around the nominal p_bar, so that about half are feasible; a few far outside the box
    P = P_NOMINAL + (r.random((n_rows, 6)) - 0.5) * 0.02 * SPAN
    kind = r.random(n_rows)
    wide = kind < 0.3
    P[wide] = LOWER - 0.2 * SPAN + r.random((int(wide.sum()), 6)) * 1.4 * SPAN
    # above p_MAX in every coordinate: many non-zero magnitude terms, whose sum depends on the
    # order of the additions (the pairwise order is checked through these)
    above = kind > 0.8
    P[above] = UPPER + r.random((int(above.sum()), 6)) * SPAN
    special = [(1, 0.0), (4, 0.0), (0, 1e200), (0, np.nan)]   # (column, value): pb2 = 0, pb5 = 0, ...
    for i, (c, value) in enumerate(special):
        if 2 + 3 * i < n_rows:
            P[2 + 3 * i, c] = value
    return P


def _evaluate(B, P, n_rows, window, use_pprev, acc_mode, viol_measure, u_over_window):
    x_start, u, x_meas, wq, xw, x2pw, ptw = window
    xc = x_meas[-1]
    if not u_over_window:
        xw, x2pw, ptw = np.empty((0, 3)), np.empty(0), np.empty((0, 6))
    # padded outputs: rows past n_rows must be left alone
    J, G = np.full((n_rows + 3, 2), -7.0), np.full((n_rows + 3, 14), -7.0)
    v, f = np.full(n_rows + 3, -7.0), np.zeros(n_rows + 3, bool)
    p_prev = P_NOMINAL * 1.01
    # kp, kd small enough that the control of a near-nominal candidate lies within [U_MIN, U_MAX]
    K.evaluate_window_into(B, P, n_rows, x_start, u, x_meas, wq, DT, xc, x_meas[-2, 1], P_NOMINAL, p_prev,
                           use_pprev, 0.5, 0.5, 0.01, xc[1] + 0.5, -1.0, acc_mode, LOWER, UPPER, U_MIN, U_MAX,
                           viol_measure, SCALE, u_over_window, xw, x2pw, ptw, J, G, v, f)
    return J, G, v, f


@pytest.mark.parametrize("n_rows", [1, 7, 8, 13, 25, 41])
@pytest.mark.parametrize("viol_measure", [K.VM_COUNT, K.VM_MAGNITUDE])
@pytest.mark.parametrize("u_over_window, bad_sample", [(False, False), (True, False), (True, True)])
@pytest.mark.parametrize("use_pprev", [False, True])
@pytest.mark.parametrize("acc_mode", [K.ACC_MODEL, K.ACC_DIFFERENCE, K.ACC_PLANT])
def test_lockstep_constraints_equal_candidate_by_candidate(n_rows, viol_measure, u_over_window, bad_sample,
                                                           use_pprev, acc_mode):
    window = _window(n_rows, bad_sample=bad_sample)
    P = _candidates(n_rows, 100 + n_rows)
    args = (P, n_rows, window, use_pprev, acc_mode, viol_measure, u_over_window)
    scalar = _evaluate(np.empty(0), *args)
    simd = _evaluate(np.empty(K.SIMD_BUFFER), *args)
    for a, b in zip(scalar, simd):
        assert a.dtype == b.dtype
        # bit for bit, including the sign of zeros and NaN payload positions
        assert np.array_equal(a.view(np.uint8), b.view(np.uint8)), (a, b)


def test_the_candidates_take_every_branch():
    """The data of the test above reaches what it claims to cover (n_rows 41, both measures)."""
    window = _window(41)
    P = _candidates(41, 141)
    J, G, v, f = _evaluate(np.empty(K.SIMD_BUFFER), P, 41, window, True, K.ACC_MODEL, K.VM_MAGNITUDE, False)
    _, _, vc, fc = _evaluate(np.empty(K.SIMD_BUFFER), P, 41, window, True, K.ACC_MODEL, K.VM_COUNT, False)
    assert f.any() and (~f).any() and np.array_equal(f, fc)
    assert (G[:41, 0] > 0).any() or (G[:41, 1] > 0).any()                   # g1 / g2 violated
    assert ((G[:41, 2:8] > 0) & np.isfinite(G[:41, 2:8])).any()            # above p_MAX
    assert ((G[:41, 8:14] > 0) & np.isfinite(G[:41, 8:14])).any()          # below p_MIN
    assert (~np.isfinite(J[:41])).any() and (~np.isfinite(G[:41, :2])).any()
    assert np.isinf(v[:41]).any() and (vc[:41] == 4.0).any()
    finite_viol = v[:41][np.isfinite(v[:41]) & (v[:41] > 0)]
    assert finite_viol.size > 0 and set(np.unique(vc[:41])) >= {0.0, 4.0}
    # some magnitude differs when its 14 terms are added one after the other, not pairwise
    t = np.maximum(G[:41], 0.0) / SCALE
    sequential = np.zeros(41)
    for c in range(14):
        sequential = sequential + t[:, c]
    ok = np.isfinite(v[:41])
    assert (sequential[ok] != v[:41][ok]).any()
    _, G_bad, _, _ = _evaluate(np.empty(K.SIMD_BUFFER), P, 41, _window(41, bad_sample=True), True, K.ACC_MODEL,
                               K.VM_MAGNITUDE, True)
    assert np.isnan(G_bad[:41, :2]).all()
