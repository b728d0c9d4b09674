"""``problems.dc_window``: g1/g2 of eqs. (15)-(16) and the violation measures by hand, J1's quadrature
readings, and the sensitivity equations (7)-(12) against finite differences."""
import numpy as np
import pytest

from motorde.controllers.inverse_dynamics import acceleration_estimate, control
from motorde.core.problem import evaluate_population
from motorde.plants.dc_motor import euler_step, nominal_parameters, true_parameters
from motorde.problems.dc_window import (ControlContext, DCWindowProblem, WindowData, control_range, simulate_window,
                                        window_objectives)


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


# --- g1/g2 and the violation measures by hand ---
# g1/g2 and the violation measures of a DC window, computed by hand (DC eqs. 2, 15-18; notes 3, 4).
#
# The control a candidate q would apply (DC eq. 2, derived sign, model acceleration) is written out
# here: u = [kp e - kd a + q1 q2 x3 - q1^2 x2 - q1 q6] / (q2 q5) + q3 x2 / q5 + q4 x3 / q5 with
# a = -q1 x2 + q2 x3 - q6 and e = w_r - x2. window.constraint_u applied: q is the candidate after
# DC eq. 28, alpha c + (1 - alpha) p_prev; raw: q = c. The magnitude measure sums each positive g
# divided by its range (36 V for g1/g2, p_MAX - p_MIN for g3/g4); count counts violated groups.
# Both engines of DCWindowProblem must give these values.
KP, KD, WR, ALPHA = 34524.0, 368.0, 52.35, 0.5
X_CTRL = np.array([1.0, 52.0, 0.08])   # near the steady state: nominal u = 23 V
LO, HI = np.array([0, 0, 0, 0, 0, -150.0]), np.array([2, 1200, 5, 100, 10, 150.0])


def u_by_hand(q):
    x2, x3 = X_CTRL[1], X_CTRL[2]
    a = -q[0] * x2 + q[1] * x3 - q[5]
    num = KP * (WR - x2) - KD * a + q[0] * q[1] * x3 - q[0] ** 2 * x2 - q[0] * q[5]
    return num / (q[1] * q[4]) + q[2] * x2 / q[4] + q[3] * x3 / q[4]


def problem(p_prev, engine):
    w = WindowData(X_CTRL.copy(), np.full(10, 24.0), np.tile(X_CTRL, (10, 1)), 0.005)
    ctx = ControlContext(x=X_CTRL, x2_prev=49.9, p_true=nominal_parameters(), p_prev=p_prev, alpha=ALPHA,
                         kp=KP, kd=KD, w_ref=WR, p1p6_sign=-1.0, acceleration="model", dt=0.005)
    return DCWindowProblem(w, ctx, LO, HI, 0.0, 36.0, engine=engine)


P_PREV = nominal_parameters()
CAND = nominal_parameters() * [1.0, 1.0, 1.0, 1.0, 0.5, 1.0]   # half p5: raw u ~ 46 V, filtered ~ 31 V


@pytest.mark.parametrize("engine", ["numpy", "numba"])
@pytest.mark.parametrize("reading", ["applied", "raw"])
def test_g1_on_the_filtered_or_the_raw_candidate(reading, engine):
    prob = problem(P_PREV if reading == "applied" else None, engine)
    G = prob.evaluate(CAND[None]).G[0]
    q = ALPHA * CAND + (1 - ALPHA) * P_PREV if reading == "applied" else CAND
    u = u_by_hand(q)
    np.testing.assert_allclose(G[:2], [u - 36.0, 0.0 - u], rtol=1e-12)
    assert (G[0] > 0) == (reading == "raw")       # the case separates the readings


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_violation_values(engine):
    c = CAND.copy()
    c[1], c[5] = 1300.0, -160.0                       # g3 (p2) = +100, g4 (p6) = +10
    X = np.vstack([nominal_parameters(), c])
    prob = problem(None, engine)
    u = u_by_hand(c)
    assert u > 36.0
    mag = evaluate_population(prob, X, "magnitude").violation
    cnt = evaluate_population(prob, X, "count").violation
    assert mag[0] == 0.0 and cnt[0] == 0.0
    np.testing.assert_allclose(mag[1], (u - 36.0) / 36.0 + 100.0 / 1200.0 + 10.0 / 300.0, rtol=1e-12)
    assert cnt[1] == 3.0                              # groups g1, g3, g4 (g2 holds)
    X[1, 4] = 0.0                                     # p5 = 0: u non-finite, maximally infeasible
    assert evaluate_population(prob, X, "magnitude").violation[1] == np.inf
    assert evaluate_population(prob, X, "count").violation[1] == 4.0


# --- the quadrature reading (note 9) ---
# window.quadrature (reading note 9): J1 of a window whose model error is known by hand.
#
# The measured states are the estimated model's own Euler trajectory (DC eq. 1, written out here)
# plus a constant offset c on every measured sample t_m+dt..t_n, and e_bar(t_m) = 0. So
# e(t_k) = c for k = 1..n and J1 = sum_k w_k |c|^2: rectangle (right end points) n dt |c|^2,
# trapezoid (n - 1/2) dt |c|^2.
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


# --- sensitivity equations against finite differences ---
# Sensitivity equations (7)-(12) and dJ1/dp_bar against central finite differences.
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
