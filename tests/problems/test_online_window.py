"""The window problem of the generic on-line family (problems/online_window.py): a plant's checks
at registration, the sensitivities as exact derivatives of the Euler model, the compiled window
evaluation against the numpy one, and from_sympy's derived Jacobians."""
from __future__ import annotations

import functools
import math

import numpy as np
import pytest

from motorde.core.errors import UserError
from motorde.core.problem import Evaluation
from motorde.problems import online_window as ow
from tests.helpers import jac_p, jac_p_jit, jac_x_jit, law, law_jit, oscillator, p_true, rhs_jit

def window(plant, compiled=None, p_prev=None) -> ow.OnlineWindowProblem:
    rng = np.random.default_rng(3)
    n, dt = 12, 0.01
    u = rng.uniform(-1, 1, n)
    x_meas = np.cumsum(rng.normal(0, 0.01, (n, 2)), axis=0) + [0.2, 0.0]
    ctl = ow.ControlSetting(0.3, x_meas[-1], 0.5, p_prev, 0.7, {"k": 3.0})
    return ow.OnlineWindowProblem(plant, ow.Controller(law, {"k": 3.0}, law_jit), 0.18, np.array([0.2, 0.0]), u,
                                  x_meas, dt, ctl, np.array([1.0, 0.0, 0.5]), np.array([8.0, 2.0, 4.0]), -2.0, 2.0,
                                  compiled=compiled)


def test_a_correct_plant_passes_its_checks():
    assert ow.check_plant(oscillator()) == []


def test_a_wrong_jacobian_is_named():
    def bad_jac_p(t, x, u, p):
        J = jac_p(t, x, u, p)
        J[:, 1, 1] *= 2.0
        return J

    problems = ow.check_plant(oscillator(jac_p=bad_jac_p))
    assert len(problems) == 1 and problems[0].startswith("jac_p[:, 1] does not match the finite differences of rhs")
    with pytest.raises(UserError, match=r"^plant 'osc': jac_p\[:, 1\] does not match .*\(docs/plugins.md, 'A plant'\)$"):
        ow.register_plant("osc", oscillator(jac_p=bad_jac_p))
    assert "osc" not in ow.PLANTS


def test_a_wrong_shape_and_a_raising_function_are_named():
    assert ow.check_plant(oscillator(jac_x=lambda t, x, u, p: np.zeros((2, 2)))) == [
        "jac_x gives shape (2, 2), expected (2, 2, 2)"]
    assert ow.check_plant(oscillator(p_true=lambda t: 1 / 0)) == [
        "a plant function raised ZeroDivisionError: division by zero"]
    assert ow.check_plant(oscillator(x0=(0.0,))) == ["x0 has 1 values and p_nominal 3; expected 2 and 3"]


def test_a_law_of_the_wrong_arity_is_refused():
    with pytest.raises(UserError, match=r"law takes 4 arguments; expected law\(t, x, r, P, gains\)"):
        ow.register_controller("osc_bad", lambda t, x, r, P: P[:, 0])


def test_the_sensitivities_are_the_derivatives_of_the_euler_model():
    """S[:, k, i, :] = d xb_k / d p_i of the discretised model: central differences of simulate."""
    pr = window(oscillator())
    P = np.array([[3.0, 0.4, 1.5], [6.0, 1.2, 3.0]])
    xb, S = ow.simulate(pr.plant, P, pr.t0, pr.x_start, pr.u, pr.dt)
    for i in range(3):
        h = 1e-6
        hi, lo = P.copy(), P.copy()
        hi[:, i] += h
        lo[:, i] -= h
        fd = (ow.simulate(pr.plant, hi, pr.t0, pr.x_start, pr.u, pr.dt)[0] -
              ow.simulate(pr.plant, lo, pr.t0, pr.x_start, pr.u, pr.dt)[0]) / (2 * h)
        np.testing.assert_allclose(S[:, :, i, :], fd, rtol=1e-6, atol=1e-10)
    assert np.all(S[:, 0] == 0.0)  # zero initial conditions
    assert np.abs(S[:, -1]).max() > 1e-4  # and they do move


@functools.cache
def compiled_kernel():
    """kernels.online's loop around the oscillator's jit functions, compiled once for the module."""
    from motorde.kernels.online import make_window_evaluator

    return make_window_evaluator(rhs_jit, jac_x_jit, jac_p_jit, law_jit, 2, 3)


@pytest.mark.parametrize("filtered", [False, True])
def test_the_compiled_window_matches_numpy(filtered):
    """kernels.online's loop around the jit functions gives numpy's J and G up to the order of sums."""
    plant = oscillator()
    kernel = compiled_kernel()

    def compiled(pr, X):
        c = pr.ctl
        J, G = np.empty((len(X), 2)), np.empty((len(X), 8))
        p_prev = np.zeros(3) if c.p_prev is None else c.p_prev
        kernel(np.ascontiguousarray(X), pr.t0, pr.x_start, pr.u, pr.x_meas, pr.dt, pr.weights, c.t, c.x, c.r,
               p_prev, c.p_prev is not None, c.alpha, np.array([c.gains["k"]]), pr.lower, pr.upper, pr.u_min,
               pr.u_max, J, G)
        return Evaluation(J, G)

    p_prev = np.array([4.0, 0.6, 2.2]) if filtered else None
    X = np.random.default_rng(5).uniform([1.0, 0.0, 0.5], [8.0, 2.0, 4.0], (16, 3))
    X[0] = [0.5, 0.1, 9.0]  # out of the box: g3/g4 must say so
    ref = window(plant, p_prev=p_prev).evaluate(X)
    fast = window(plant, compiled=compiled, p_prev=p_prev).evaluate(X)
    np.testing.assert_allclose(fast.J, ref.J, rtol=1e-12, atol=0)
    np.testing.assert_allclose(fast.G, ref.G, rtol=1e-12, atol=1e-14)
    assert ref.G[0, 2 + 2] > 0 and ref.G[0, 5] > 0  # p2 above its bound, p0 below its own


def test_from_sympy_derives_the_jacobians_and_the_fast_path():
    sp = pytest.importorskip("sympy")
    x0, x1, u = sp.symbols("x0 x1 u")
    a, b, c = sp.symbols("a b c")
    plant = ow.from_sympy([x0, x1], [a, b, c], u, [x1, -a * sp.sin(x0) - b * x1 + c * u], p_true=p_true,
                          p_nominal=(4.0, 0.5, 2.0), x0=(0.2, 0.0))
    assert ow.check_plant(plant) == []
    x, p, uu = np.array([[0.3, -0.2], [1.1, 0.4]]), np.array([[3.0, 0.4, 1.5], [6.0, 1.2, 3.0]]), np.array([0.5, -1.0])
    np.testing.assert_array_equal(plant.rhs(0.0, x, uu, p)[:, 1],
                                  [-p[i, 0] * math.sin(x[i, 0]) - p[i, 1] * x[i, 1] + p[i, 2] * uu[i] for i in range(2)])
    np.testing.assert_array_equal(plant.jac_p(0.0, x, uu, p)[:, 1], np.stack([-np.array([math.sin(v) for v in x[:, 0]]),
                                                                              -x[:, 1], uu], axis=1))
    np.testing.assert_array_equal(plant.jac_x(0.0, x, uu, p)[:, 1, 0], [-p[i, 0] * math.cos(x[i, 0]) for i in range(2)])
    f_rhs, f_jx, f_jp = plant.jit
    out, A, B = np.empty(2), np.empty((2, 2)), np.empty((2, 3))
    f_rhs(0.0, x[1], uu[1], p[1], out)
    f_jx(0.0, x[1], uu[1], p[1], A)
    f_jp(0.0, x[1], uu[1], p[1], B)
    np.testing.assert_array_equal(out, plant.rhs(0.0, x, uu, p)[1])
    np.testing.assert_array_equal(A, plant.jac_x(0.0, x, uu, p)[1])
    np.testing.assert_array_equal(B, plant.jac_p(0.0, x, uu, p)[1])
