"""The DC-motor plant of eq. (1) against analytic and reference solutions."""
import numpy as np
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from motorde.plants.dc_motor import euler_step, nominal_parameters, physical_parameters, rhs, true_parameters


def linear_system(p, u):
    A = np.array([[0, 1, 0], [0, -p[0], p[1]], [0, -p[2], -p[3]]], float)
    b = np.array([0.0, -p[5], p[4] * u])
    return A, b


def analytic(p, u, x0, t):
    """x(t) = e^{At} x0 + A^{-1}(e^{At} - I) b for constant p and u; A is singular (x1 is an
    integrator), so use the augmented-matrix form of the variation-of-constants formula."""
    A, b = linear_system(p, u)
    M = np.zeros((4, 4))
    M[:3, :3], M[:3, 3] = A, b
    E = expm(M * t)
    return E[:3, :3] @ x0 + E[:3, 3]


def euler(p, u, x0, T, dt):
    x = np.array(x0, float)
    for _ in range(int(round(T / dt))):
        x = euler_step(x, u, p, dt)
    return x


def test_nominal_parameters_match_table_1():
    p = nominal_parameters()
    np.testing.assert_allclose(p, [5.85e-4 / 3.45e-4, 0.3946 / 3.45e-4, 0.4133 / 0.10244, 9.665 / 0.10244,
                                   1 / 0.10244, 0.0], rtol=1e-12)


def test_p2_peaks_near_1398_outside_the_design_box():
    # Reading note 1: km/J0 peaks near 1398 although p_max[1] = 1200.
    t = np.linspace(0, 3, 300001)
    peak = true_parameters(t)[:, 1].max()
    assert 1390 < peak < 1405


def test_load_step_only_on_its_window():
    tau = physical_parameters(np.array([0.99, 1.0, 1.5, 2.0, 2.01]))["tauL"]
    assert tau.tolist() == [0.0, 0.05, 0.05, 0.05, 0.0]


def test_euler_converges_to_the_analytic_solution_at_first_order():
    p = true_parameters(0.4)  # a frozen, drifted parameter set
    p[5] = 0.05 / 3.45e-4     # with the load
    x0, u, T = np.array([0.0, 10.0, 0.5]), 24.0, 0.05
    exact = analytic(p, u, x0, T)
    errs = [np.abs(euler(p, u, x0, T, dt) - exact).max() for dt in (2e-5, 1e-5)]
    # Global error of explicit Euler is O(dt): halving dt halves it (ratio 2 within 10 %).
    assert 1.8 < errs[0] / errs[1] < 2.2
    # and is small in physical terms: below 0.05 rad/s on a speed of ~50 rad/s at dt = 1e-5 s.
    assert errs[1] < 0.05


def test_steady_state_speed():
    # Setting dx/dt = 0 in eq. (1): x2 = (p2 p5 u - p4 p6) / (p1 p4 + p2 p3).
    p = nominal_parameters()
    u = 20.0
    w_ss = (p[1] * p[4] * u - p[3] * p[5]) / (p[0] * p[3] + p[1] * p[2])
    x = analytic(p, u, np.zeros(3), 5.0)
    np.testing.assert_allclose(x[1], w_ss, rtol=1e-9)
    np.testing.assert_allclose(rhs(0.0, x, u, p)[1:], 0.0, atol=1e-6)


def test_euler_with_drifting_parameters_matches_solve_ivp():
    # The true plant with time-varying p(t), u = 20 V, against Radau at rtol 1e-10.
    u, T = 20.0, 0.5
    ref = solve_ivp(lambda t, x: rhs(t, x, u, true_parameters(t)), (0, T), np.zeros(3), method="Radau",
                    rtol=1e-10, atol=1e-12).y[:, -1]
    dt = 1e-5
    x = np.zeros(3)
    for k in range(int(round(T / dt))):
        x = euler_step(x, u, true_parameters(k * dt), dt)
    # Euler's O(dt) error at dt = 1e-5 s: within 0.02 rad/s on ~48 rad/s and 2 mA on the current.
    assert abs(x[1] - ref[1]) < 0.02
    assert abs(x[2] - ref[2]) < 2e-3


def test_planning_dc_runs_starts_no_numba():
    # issue 26: a `motorde` process that only plans DC-motor runs (or finds them all finished)
    # must not pay numba's start (~0.5 s of CPU); the plant imports kernels.libm when it computes
    import subprocess
    import sys

    code = ("import sys, motorde.plants.dc_motor, motorde.families.dc_motor.loop, motorde.runner.runner; "
            "print('numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"
    code = ("import sys, motorde.plants.dc_motor as d; d.physical_parameters(0.5); print('numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "True"  # the check above would pass on a broken subprocess otherwise
