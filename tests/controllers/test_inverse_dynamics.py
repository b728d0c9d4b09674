"""Eq. (2): with the true parameters the inverse dynamics impose d2x2/dt2 = kp e + kd de."""
import numpy as np

from motorde.controllers.inverse_dynamics import KD, KP, W_REF, acceleration_estimate, control
from motorde.plants.dc_motor import rhs, true_parameters


def second_derivative_of_speed(x, u, p):
    dx = rhs(0.0, x, u, p)
    return -p[0] * dx[1] + p[1] * dx[2]  # d/dt of (-p1 x2 + p2 x3 - p6), p constant


def test_derived_sign_linearises_the_speed_loop():
    p = true_parameters(1.3)  # load on: p6 != 0, where the two signs differ
    x = np.array([3.0, 50.0, 1.2])
    acc = acceleration_estimate("model", x, p[None], x2_prev=0.0, dt=0.005, p_true=p)
    u = control(x, p[None], acc, p1p6_sign=-1.0)[0]
    e, de = W_REF - x[1], -rhs(0.0, x, u, p)[1]
    np.testing.assert_allclose(second_derivative_of_speed(x, u, p), KP * e + KD * de, rtol=1e-10)


def test_printed_sign_misses_by_two_p1_p6():
    p = true_parameters(1.3)
    x = np.array([3.0, 50.0, 1.2])
    acc = acceleration_estimate("model", x, p[None], x2_prev=0.0, dt=0.005, p_true=p)
    u_d = control(x, p[None], acc, p1p6_sign=-1.0)[0]
    u_p = control(x, p[None], acc, p1p6_sign=+1.0)[0]
    np.testing.assert_allclose((u_p - u_d) * p[1] * p[4], 2 * p[0] * p[5], rtol=1e-10)


def test_acceleration_estimates():
    p = true_parameters(0.0)
    x = np.array([0.0, 40.0, 2.0])
    pb = np.vstack([p, 2 * p])
    model = acceleration_estimate("model", x, pb, x2_prev=39.0, dt=0.005, p_true=p)
    np.testing.assert_allclose(model, [-p[0] * 40 + p[1] * 2 - p[5], -2 * p[0] * 40 + 2 * p[1] * 2 - 2 * p[5]])
    diff = acceleration_estimate("difference", x, pb, x2_prev=39.0, dt=0.005, p_true=p)
    np.testing.assert_allclose(diff, [200.0, 200.0])
    plant = acceleration_estimate("plant", x, pb, x2_prev=39.0, dt=0.005, p_true=p)
    np.testing.assert_allclose(plant, model[0])


def test_zero_gain_candidates_give_non_finite_u_without_warnings():
    x = np.array([0.0, 40.0, 2.0])
    pb = np.zeros((2, 6))
    u = control(x, pb, np.zeros(2))
    assert not np.isfinite(u).any()
