"""CVT kernels: the lockstep (SIMD) population kernel against the one-design-at-a-time kernel.

The two run the same operations in the same order except cos/sin of theta_R (a Taylor
polynomial on [-pi/4, pi/4] instead of libm, within one unit in the last place), so on the
designs the optimisers keep (feasible, eq. 23) the objectives must agree to a few ulp. The
Radau check of the population kernel is tests/plants/test_cvt.py.
"""
import numpy as np
import pytest

from motorde.kernels.cvt import LANES, sincos_wrapped
from motorde.plants.cvt import CVTParams, simulate
from motorde.problems.cvt import constraints

P = CVTParams(dt=2e-3, rho=1000.0, r_c=0.2005, r_s=0.05, J_eq=1e-8, mu=0.3, phi2_half=True)
LOWER = np.array([12.0, 0.0015, 0.02, 0.02, 5.0, 0.01])   # configs/cvt_mde.yaml
UPPER = np.array([40.0, 0.0025, 0.03, 0.10, 10.0, 1.0])


def test_sincos_polynomial_within_one_ulp_of_libm_on_the_wrapped_range():
    x = np.linspace(-np.pi / 4 * (1 + 1e-9), np.pi / 4 * (1 + 1e-9), 4001)
    cs = np.array([sincos_wrapped(v) for v in x])
    assert np.max(np.abs(cs[:, 0] - np.cos(x))) <= np.spacing(1.0) / 2 * 1.01   # |cos| <= 1: ulp <= 1.1e-16
    assert np.max(np.abs(cs[:, 1] - np.sin(x)) / np.spacing(np.abs(np.sin(x)) + 1e-300)) <= 1.0


def test_population_kernel_equals_sequential_on_feasible_designs():
    # ~10 % of the box is feasible; 2,000 draws give ~200 designs in 25 SIMD blocks
    X = LOWER + np.random.default_rng(11).random((2000, 6)) * (UPPER - LOWER)
    X = X[np.all(constraints(X, P.r_c) <= 0.0, axis=1)]
    assert X.shape[0] > 100
    seq = simulate(X, P, kernel="sequential")
    pop = simulate(X, P, kernel="population")
    assert np.all(np.isfinite(seq))
    # 1-ulp differences in cos/sin, integrated over 5,000 well-conditioned steps: observed <= 4.4e-16
    np.testing.assert_allclose(pop, seq, rtol=1e-13, atol=0.0)


def test_population_kernel_flags_the_same_designs_as_nan():
    # J2 <= 0 (the rotor hub outgrows r_c: e_max + m N > 0.19 m) and a design count that leaves a
    # partly filled last block: padding lanes must not leak into real rows
    X = LOWER + np.random.default_rng(5).random((2 * LANES + 3, 6)) * (UPPER - LOWER)
    X[[1, LANES + 2, 2 * LANES + 2], 3] = 0.25
    seq = simulate(X, P, kernel="sequential")
    pop = simulate(X, P, kernel="population")
    assert np.array_equal(np.isnan(pop), np.isnan(seq))
    assert np.isnan(pop[[1, LANES + 2, 2 * LANES + 2]]).all()
    assert np.isfinite(pop).all(axis=1).sum() == X.shape[0] - 3


def test_unknown_kernel_is_refused():
    with pytest.raises(ValueError, match="kernel"):
        simulate(LOWER[None, :], P, kernel="simd")


def test_compiled_equations_equal_their_python_source():
    # plants.cvt runs the kernels' equations as plain Python (py_func) for the stiff reference;
    # compiled, the same source must give the same numbers (to rounding of libm vs numba's cos)
    from motorde.kernels import cvt as C
    from motorde.plants.cvt import closed_loop_rhs, plant_params

    r = np.random.default_rng(2)
    for p in LOWER + r.random((5, 6)) * (UPPER - LOWER):
        q = plant_params(p, P)
        J1, J2 = C.inertias(p, P.rho, P.r_c, P.r_s)
        assert (J1, J2) == pytest.approx((q.J1, q.J2), rel=1e-15)
        f = closed_loop_rhs(p, P)
        for _ in range(20):
            t = r.uniform(0, 10)
            x = np.array([r.uniform(2, 8), r.normal(), r.uniform(0, 0.02), r.normal(0, 0.01), r.normal(), 0, 0])
            th = C.theta_R(x[0], t)
            assert -np.pi / 4 - 1e-12 <= th <= np.pi / 4 + 1e-12
            cs, sn = np.cos(th), np.sin(th)
            d = f(t, x)
            assert d[0] == pytest.approx(C.rotor_acceleration(x[0], x[2], x[3], cs, sn, q.r2, q.pmu, q.J1, q.J2,
                                                              q.b1, q.b2, q.T_m, q.T_L), rel=1e-13)
            assert d[5] == pytest.approx(C.phi1_integrand(q.rL, x[2], cs, q.p1), rel=1e-13)
            u = C.pi_control(x[0], x[4], p[4], p[5], P.x_ref)
            assert d[6] == pytest.approx(0.5 * u * u, rel=1e-13) and d[4] == P.x_ref - x[0]


def test_plant_rhs_follows_the_dc_convention():
    # rhs(t, x, u, params) as plants.dc_motor: the drive is linear in u, the rotor does not see u
    from motorde.plants.cvt import plant_params, rhs

    q = plant_params(np.array([28.8, 0.00176, 0.0203, 0.055, 5.02, 0.0172]), P)
    x = np.array([7.0, 0.1, 0.01, 0.002])
    d0, d1, d2 = (rhs(0.3, x, u, q) for u in (0.0, 1.0, 2.0))
    assert d1[0] == d0[0] and d1[2] == d0[2] == x[3] and d1[3] == d0[3]
    assert d2[1] - d1[1] == pytest.approx(d1[1] - d0[1], rel=1e-12) and d1[1] > d0[1]
