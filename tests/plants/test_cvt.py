"""CVT plant: the exponential integrator against a tight-tolerance stiff reference solver."""
import numpy as np
import pytest

from motorde.plants.cvt import CVTParams, reference, simulate

# Table IV row 12 under the calibrated constants of configs/cvt_*.yaml
P = CVTParams(dt=2e-3, rho=1000.0, r_c=0.2005, r_s=0.05, J_eq=1e-8, mu=0.3, phi2_half=True)
X12 = np.array([28.843277, 0.001764, 0.020282, 0.055027, 5.024443, 0.017157])


@pytest.fixture(scope="module")
def radau_x12():
    return reference(X12, P, method="Radau", rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("kernel", ["population", "sequential"])
def test_integrator_matches_radau_within_0p1_percent(radau_x12, kernel):
    ours = simulate(X12[None, :], P, kernel=kernel)[0]
    assert np.all(np.abs(ours / radau_x12 - 1) < 1e-3)


def test_population_evaluation_equals_one_by_one():
    X = np.array([X12, [13.4459, 0.0019, 0.02, 0.0826, 5.0, 0.01]])
    both = simulate(X, P)
    single = np.vstack([simulate(x[None, :], P) for x in X])
    assert np.array_equal(both, single)


def test_phi1_without_offset_is_20_over_N():
    # e = 0 throughout (offset drive frozen by an enormous J_eq) gives L1 = 2 / N, so Phi1 = 10 * 2 / N
    Pf = P.with_(J_eq=1e6)
    N = 30.0
    x = np.array([N, 0.0017, 0.02, 0.06, 5.0, 0.01])
    assert simulate(x[None, :], Pf)[0, 0] == pytest.approx(20.0 / N, rel=1e-4)
