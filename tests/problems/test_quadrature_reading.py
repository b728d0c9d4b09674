"""window.quadrature (reading note 9): J1 of a window whose model error is known by hand.

The measured states are the estimated model's own Euler trajectory (DC eq. 1, written out here)
plus a constant offset c on every measured sample t_m+dt..t_n, and e_bar(t_m) = 0. So
e(t_k) = c for k = 1..n and J1 = sum_k w_k |c|^2: rectangle (right end points) n dt |c|^2,
trapezoid (n - 1/2) dt |c|^2.
"""
import numpy as np
import pytest

from motorde.plants.dc_motor import nominal_parameters
from motorde.problems.dc_window import WindowData, window_objectives

DT, N = 0.005, 10
C = np.array([0.01, -0.2, 0.05])


def _window(p):
    x = np.array([0.3, 50.0, 0.08])
    u = np.linspace(20.0, 24.0, N)
    traj = []
    for k in range(N):
        x = x + DT * np.array([x[1], -p[0] * x[1] + p[1] * x[2] - p[5], -p[2] * x[1] - p[3] * x[2] + p[4] * u[k]])
        traj.append(x)
    return WindowData(np.array([0.3, 50.0, 0.08]), u, np.array(traj) + C, DT)


@pytest.mark.parametrize("rule,n_weights", [("rectangle", N), ("trapezoid", N - 0.5)])
def test_j1_by_hand(rule, n_weights):
    p = nominal_parameters()
    J, _ = window_objectives(p[None], _window(p), rule)
    np.testing.assert_allclose(J[0, 0], n_weights * DT * (C @ C), rtol=1e-9)
