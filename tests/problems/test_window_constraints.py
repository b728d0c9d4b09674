"""g1/g2 of eqs. (15)-(16): the control a candidate would produce, next step or whole window."""
import numpy as np

from motorde.controllers.inverse_dynamics import acceleration_estimate, control
from motorde.plants.dc_motor import true_parameters
from motorde.problems.dc_window import ControlContext, DCWindowProblem, WindowData, control_range


def ctx(**kw):
    base = dict(x=np.array([1.0, 50.0, 0.2]), x2_prev=49.0, p_true=true_parameters(0.5), p_prev=None,
                alpha=0.5, kp=34524.0, kd=368.0, w_ref=52.35, p1p6_sign=-1.0, acceleration="model", dt=0.005)
    base.update(kw)
    return ControlContext(**base)


P = true_parameters(0.5)[None] * np.array([[1.0], [0.9], [1.1]])


def test_next_only_range_is_the_next_control():
    c = ctx()
    lo, hi = control_range(P, c)
    acc = acceleration_estimate("model", c.x, P, x2_prev=c.x2_prev, dt=c.dt, p_true=c.p_true)
    u = control(c.x, P, acc)
    np.testing.assert_array_equal(lo, u)
    np.testing.assert_array_equal(hi, u)


def test_window_range_covers_every_sample():
    xs = np.array([[0.0, 48.0, 0.3], [0.2, 49.0, 0.25], [0.5, 51.0, 0.1]])
    c = ctx(x_window=xs, x2_prev_window=np.array([47.0, 48.0, 49.0]), p_true_window=np.tile(true_parameters(0.5), (3, 1)))
    lo, hi = control_range(P, c)
    us = [control(c.x, P, acceleration_estimate("model", c.x, P, x2_prev=0, dt=c.dt, p_true=c.p_true))]
    for x in xs:
        us.append(control(x, P, acceleration_estimate("model", x, P, x2_prev=0, dt=c.dt, p_true=c.p_true)))
    us = np.array(us)
    np.testing.assert_allclose(lo, us.min(axis=0))
    np.testing.assert_allclose(hi, us.max(axis=0))


def test_filter_blends_the_candidate_with_the_previous_choice():
    prev = true_parameters(0.4)
    c = ctx(p_prev=prev)
    u = control_range(P, c)[0]
    blended = 0.5 * P + 0.5 * prev
    acc = acceleration_estimate("model", c.x, blended, x2_prev=0, dt=c.dt, p_true=c.p_true)
    np.testing.assert_allclose(u, control(c.x, blended, acc))


def test_problem_marks_bound_and_u_violations():
    w = WindowData(np.array([1.0, 50.0, 0.2]), np.full(10, 24.0), np.tile([1.0, 50.0, 0.2], (10, 1)), 0.005)
    lo, hi = np.array([0, 0, 0, 0, 0, -150.0]), np.array([2, 1200, 5, 100, 10, 150.0])
    prob = DCWindowProblem(w, ctx(), lo, hi, 0.0, 36.0)
    X = np.vstack([[1.6, 1100, 4, 94, 9.7, 0], [1.6, 1300, 4, 94, 9.7, 0], [1.6, 1100, 4, 94, 0.01, 0]])
    G = prob.evaluate(X).G
    assert (G[0] <= 0).all()                       # nominal-like candidate satisfies everything
    assert G[1, 2 + 1] > 0                         # g3 for p2 = 1300 > 1200
    assert G[2, 0] > 0                             # tiny p5 -> huge u -> g1 violated
