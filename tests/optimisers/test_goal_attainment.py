"""The SQP reading options of goal attainment (SQPSettings) on a constructed problem whose
answer is known by hand: two quadratic objectives of the design, no active constraint.

    Phi1 = 1 + (v1 - 0.7)^2,  Phi2 = 1 + (v1 - 0.3)^2   (v = the design scaled to the box; the
    other five components do not matter). Weights [0.5, 0.5], goals [1, 1]: the goal-attainment
    optimum is v1 = 0.5, lambda = 2 * 0.04 = 0.08.
"""
from __future__ import annotations

import numpy as np
import pytest

from motorde.optimisers import goal_attainment as ga
from motorde.optimisers.goal_attainment import SQPSettings, goal_attainment

LOWER = np.array([12.0, 0.0015, 0.02, 0.02, 5.0, 0.01])
UPPER = np.array([40.0, 0.0025, 0.03, 0.10, 10.0, 1.0])
START = LOWER + 0.2 * (UPPER - LOWER)


class Quadratic:
    """Problem stub: objectives and gradient by hand; records every design it simulates."""

    normalised = True
    W = np.ones(2)
    params = type("P", (), {"r_c": 0.2})()

    def __init__(self, nan_at=None):
        self.lower, self.upper = LOWER, UPPER
        self.seen: list[np.ndarray] = []
        self.gradient_calls = 0
        self.nan_at = nan_at

    def _v1(self, p):
        return (p[0] - LOWER[0]) / (UPPER[0] - LOWER[0])

    def objectives(self, X):
        X = np.atleast_2d(X)
        self.seen += [x.copy() for x in X]
        v = (X[:, 0] - LOWER[0]) / (UPPER[0] - LOWER[0])
        out = np.stack([1 + (v - 0.7) ** 2, 1 + (v - 0.3) ** 2], axis=1)
        if self.nan_at is not None:
            out[np.all(np.isclose(X, self.nan_at), axis=1)] = np.nan
        return out

    def gradient(self, p):
        self.gradient_calls += 1
        v, s = self._v1(p), 1.0 / (UPPER[0] - LOWER[0])
        G = np.zeros((2, 6))
        G[:, 0] = [2 * (v - 0.7) * s, 2 * (v - 0.3) * s]
        return G


@pytest.fixture(autouse=True)
def no_constraints(monkeypatch):
    """g1..g9 inactive: the stub's optimum is interior."""
    monkeypatch.setattr(ga, "constraints", lambda X, r_c: -np.ones((np.atleast_2d(X).shape[0], 9)))
    monkeypatch.setattr(ga, "constraint_jacobian", lambda x: np.zeros((9, 6)))


def _run(problem, **kw):
    return goal_attainment(problem, START, np.array([0.5, 0.5]), settings=SQPSettings(**kw))


@pytest.mark.parametrize("kw", [{}, {"gradients": "finite_difference"}, {"scaling": "none"},
                                {"gradients": "finite_difference", "scaling": "none"}])
def test_every_reading_finds_the_hand_optimum(kw):
    res = _run(Quadratic(), **kw)
    assert res.converged, res.message
    assert (res.p[0] - LOWER[0]) / (UPPER[0] - LOWER[0]) == pytest.approx(0.5, abs=1e-4)
    assert res.lam == pytest.approx(0.08, abs=1e-6)


def test_finite_differences_never_call_the_sensitivity_gradient():
    sens, fd = Quadratic(), Quadratic()
    _run(sens)
    _run(fd, gradients="finite_difference")
    assert sens.gradient_calls > 0 and fd.gradient_calls == 0


@pytest.mark.parametrize("scaling, step_p0", [
    ("box", np.sqrt(np.finfo(float).eps) * (UPPER[0] - LOWER[0])),    # v1 = 0.2: step sqrt(eps) in v
    ("none", np.sqrt(np.finfo(float).eps) * START[0]),                 # p1 = 17.6: step sqrt(eps) |p1|
])
def test_fd_step_follows_matlab_rule_in_the_solver_variables(scaling, step_p0):
    prob = Quadratic()
    _run(prob, gradients="finite_difference", scaling=scaling)
    first, perturbed = prob.seen[0], prob.seen[1]  # the start, then its first forward step
    assert perturbed[0] - first[0] == pytest.approx(step_p0, rel=1e-6)
    assert np.array_equal(perturbed[1:], first[1:])


def test_fd_step_is_at_least_diff_min_change():
    prob = Quadratic()
    _run(prob, gradients="finite_difference", scaling="none")
    m_step = prob.seen[2][1] - prob.seen[0][1]  # m = 0.0017 < 1: step sqrt(eps) = 1.5e-8 >= 1e-8
    assert m_step == pytest.approx(np.sqrt(np.finfo(float).eps), rel=1e-6)


def test_an_ode_failure_ends_the_run_only_under_diverge():
    nan_start = Quadratic(nan_at=START)
    res = _run(nan_start, ode_failure="diverge")
    assert not res.converged and res.status == -1 and "ODE" in res.message
    assert len(nan_start.seen) == 2  # the start, then the final re-evaluation of where it stopped
    res = _run(Quadratic(nan_at=START), ode_failure="penalise")
    assert res.status != -1


def test_the_evaluation_limit_ends_the_run_as_diverged():
    prob = Quadratic()
    res = _run(prob, gradients="finite_difference", max_evaluations=10)
    assert not res.converged and res.status == -2
    assert len(prob.seen) == 10 + 1  # ten evaluations, plus the final re-evaluation
    assert _run(Quadratic(), gradients="finite_difference", max_evaluations=10_000).converged


class Shifted(Quadratic):
    """The goal optimum at v1 = 1.3, outside the box [0, 1]."""

    def objectives(self, X):
        X = np.atleast_2d(X)
        self.seen += [x.copy() for x in X]
        v = (X[:, 0] - LOWER[0]) / (UPPER[0] - LOWER[0])
        return np.stack([1 + (v - 1.5) ** 2, 1 + (v - 1.1) ** 2], axis=1)

    def gradient(self, p):
        self.gradient_calls += 1
        v, s = self._v1(p), 1.0 / (UPPER[0] - LOWER[0])
        G = np.zeros((2, 6))
        G[:, 0] = [2 * (v - 1.5) * s, 2 * (v - 1.1) * s]
        return G


@pytest.mark.parametrize("box, v1", [(True, 1.0), (False, 1.3)])
def test_box_bounds_hold_the_iterates_only_when_on(box, v1):
    res = _run(Shifted(), box_bounds=box)
    assert res.converged, res.message
    assert (res.p[0] - LOWER[0]) / (UPPER[0] - LOWER[0]) == pytest.approx(v1, abs=1e-4)
