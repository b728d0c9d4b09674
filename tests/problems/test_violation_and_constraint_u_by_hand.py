"""g1/g2 and the violation measures of a DC window, computed by hand (DC eqs. 2, 15-18; notes 3, 4).

The control a candidate q would apply (DC eq. 2, derived sign, model acceleration) is written out
here: u = [kp e - kd a + q1 q2 x3 - q1^2 x2 - q1 q6] / (q2 q5) + q3 x2 / q5 + q4 x3 / q5 with
a = -q1 x2 + q2 x3 - q6 and e = w_r - x2. window.constraint_u applied: q is the candidate after
DC eq. 28, alpha c + (1 - alpha) p_prev; raw: q = c. The magnitude measure sums each positive g
divided by its range (36 V for g1/g2, p_MAX - p_MIN for g3/g4); count counts violated groups.
Both engines of DCWindowProblem must give these values.
"""
import numpy as np
import pytest

from motorde.core.problem import evaluate_population
from motorde.plants.dc_motor import nominal_parameters
from motorde.problems.dc_window import ControlContext, DCWindowProblem, WindowData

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
