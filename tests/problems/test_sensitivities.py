"""Sensitivity equations (7)-(12) and dJ1/dp_bar against central finite differences."""
import numpy as np
import pytest

from motorde.plants.dc_motor import euler_step, true_parameters
from motorde.problems.dc_window import WindowData, simulate_window, window_objectives


@pytest.fixture
def window():
    """Ten steps of the true plant at t ~ 1.2 s (load on) under a varying input."""
    dt = 0.005
    x = np.array([10.0, 50.0, 1.3])
    xs, us = [x], []
    for k in range(10):
        u = 22.0 + 2.0 * np.sin(k)
        x = euler_step(x, u, true_parameters(1.2 + k * dt), dt)
        xs.append(x)
        us.append(u)
    return WindowData(xs[0], np.array(us), np.array(xs[1:]), dt)


CANDIDATE = np.array([[1.6, 1100.0, 4.1, 92.0, 9.5, 120.0]])


def test_state_sensitivities_match_finite_differences(window):
    _, S = simulate_window(CANDIDATE, window)
    for i in range(6):
        h = 1e-6 * max(abs(CANDIDATE[0, i]), 1.0)
        up, dn = CANDIDATE.copy(), CANDIDATE.copy()
        up[0, i] += h
        dn[0, i] -= h
        fd = (simulate_window(up, window)[0] - simulate_window(dn, window)[0]) / (2 * h)
        # The Euler sensitivity recursion is the exact derivative of the Euler map, so only
        # the O(h^2) truncation and rounding (~1e-10 relative) separate the two.
        np.testing.assert_allclose(S[0, :, i, :], fd[0], rtol=1e-6, atol=1e-9 * np.abs(fd).max())


@pytest.mark.parametrize("rule", ["rectangle", "trapezoid"])
def test_gradient_of_discretised_J1_matches_finite_differences(window, rule):
    _, grad = window_objectives(CANDIDATE, window, rule)
    for i in range(6):
        h = 1e-6 * max(abs(CANDIDATE[0, i]), 1.0)
        up, dn = CANDIDATE.copy(), CANDIDATE.copy()
        up[0, i] += h
        dn[0, i] -= h
        fd = (window_objectives(up, window, rule)[0][0, 0] - window_objectives(dn, window, rule)[0][0, 0]) / (2 * h)
        np.testing.assert_allclose(grad[0, i], fd, rtol=1e-5, atol=1e-12)


def test_the_generating_parameters_give_zero_model_error():
    # Data made by the same Euler model with frozen p: the estimated model reproduces it exactly,
    # so J1 vanishes to rounding while a 5 % perturbed candidate does not.
    dt, p = 0.005, true_parameters(1.2)
    x = np.array([10.0, 50.0, 1.3])
    xs, us = [x], []
    for k in range(10):
        us.append(22.0 + 2.0 * np.sin(k))
        x = euler_step(x, us[-1], p, dt)
        xs.append(x)
    w = WindowData(xs[0], np.array(us), np.array(xs[1:]), dt)
    J_true, _ = window_objectives(p[None], w)
    J_off, _ = window_objectives(p[None] * 1.05, w)
    assert J_true[0, 0] < 1e-20 and J_true[0, 1] < 1e-12
    assert J_off[0, 0] > 1e-4


def test_population_rows_are_independent(window):
    rng = np.random.default_rng(0)
    P = CANDIDATE * (1 + 0.1 * rng.standard_normal((7, 6)))
    J_all, _ = window_objectives(P, window)
    for r in range(7):
        J_one, _ = window_objectives(P[r:r + 1], window)
        np.testing.assert_allclose(J_all[r], J_one[0], rtol=1e-13)
