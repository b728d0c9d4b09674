"""CVT problem: constraints on hand-checked designs, sensitivity gradients."""
from __future__ import annotations

import numpy as np
import pytest

from motorde.plants.cvt import CVTParams, sensitivities, simulate
from motorde.problems.cvt import constraint_jacobian, constraints


P = CVTParams(dt=2e-3, rho=1000.0, r_c=0.2005, r_s=0.05, J_eq=1e-8, mu=0.3, phi2_half=True)
# N=20, m=0.002, h=0.02, e_max=0.06, Kp=5, KI=0.1 -> mN = 0.04; values below by hand from eq. (23)
X = np.array([20.0, 0.002, 0.02, 0.06, 5.0, 0.1])
G_HAND = [0.01 - 0.002 * 17.5, 6 - 10, 10 - 12, 0.04 - 0.06, 0.06 - 0.1, 12 - 20, 0.0,
          0.02 - (0.2005 - np.sqrt(2) * 0.1), 0.0254 - 0.04]


@pytest.mark.parametrize("k", range(9))
def test_constraint_value_by_hand(k):
    assert constraints(X[None, :], 0.2005)[0, k] == pytest.approx(G_HAND[k], abs=1e-12)


def test_table_I_p1_violates_g4():
    p1 = np.array([38, 0.0017, 0.02, 0.0636, 10.0, 1.0])  # mN = 0.0646 > e_max
    assert constraints(p1[None, :], 0.3)[0, 3] > 0


def test_table_I_p2_violates_g5():
    p2 = np.array([13.4459, 0.0019, 0.02, 0.0826, 5.0, 0.01])  # e_max / mN = 3.23 > 2.5
    assert constraints(p2[None, :], 0.3)[0, 4] > 0


def test_constraint_jacobian_matches_central_differences():
    J = constraint_jacobian(X)
    fd = np.empty_like(J)
    for j in range(6):
        h = 1e-7 * max(abs(X[j]), 1e-3)
        e = np.zeros(6); e[j] = h
        fd[:, j] = (constraints((X + e)[None], 0.2005)[0] - constraints((X - e)[None], 0.2005)[0]) / (2 * h)
    assert np.allclose(J, fd, rtol=1e-6, atol=1e-6)


def test_sensitivities_match_finite_differences_without_events():
    # a relative step of 3e-7 moves no theta_R wrap / grid kink (1e-6 already does for N, Kp: the
    # jump-term gap, docs/reproduction-cvt.md) and is above round-off: the plain sensitivity is exact there
    x = np.array([28.843277, 0.001764, 0.020282, 0.055027, 5.024443, 0.017157])
    S = sensitivities(x, P)[0]
    fd = np.empty_like(S)
    for j in range(6):
        h = 3e-7 * abs(x[j])
        e = np.zeros(6); e[j] = h
        fd[:, j] = (simulate((x + e)[None], P)[0] - simulate((x - e)[None], P)[0]) / (2 * h)
    assert np.allclose(S, fd, rtol=1e-4)


# --- Table II's start points by hand ---
# Feasibility of Table II's four start points under the calibrated model (r_c = 0.2005 m),
# each constraint value worked out by hand from CVT eq. (23).
R_C = 0.2005
# (start, the g_k that must be violated, one hand value among them: (k, g_k))
CASES = [
    ([13.4459, 0.0019, 0.02, 0.0826, 5.0, 0.01], {5}, (5, 0.0826 - 2.5 * 13.4459 * 0.0019)),  # p2: e_max > 2.5 mN
    ([38, 0.0017, 0.02, 0.0636, 10.0, 1.0], {4, 8}, (4, 38 * 0.0017 - 0.0636)),             # p1: mN > e_max
    ([28.8432, 0.0017, 0.02, 0.0550, 5.024, 0.017], set(),
     (8, 0.020 - (R_C - np.sqrt(2) * (0.0550 + 28.8432 * 0.0017)))),                         # margin 0.033 m
    ([30.77, 0.0017, 0.02, 0.0694, 5.121, 0.010], set(),
     (8, 0.020 - (R_C - np.sqrt(2) * (0.0694 + 30.77 * 0.0017)))),                           # margin 0.008 m
]


@pytest.mark.parametrize("start, violated, hand", CASES)
def test_table_ii_start_feasibility(start, violated, hand):
    g = constraints(np.array(start, float)[None, :], R_C)[0]
    assert {k + 1 for k in np.flatnonzero(g > 0)} == violated
    k, value = hand
    assert g[k - 1] == pytest.approx(value, rel=1e-12)
