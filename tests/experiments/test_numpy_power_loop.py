"""``dc_kernels.np_power`` is np.power bit for bit: the kernels call numpy's own float64 loop.

On AVX-512 machines numpy's np.power is SVML's vectorised pow, which differs from libm's pow
(what ``x ** e`` compiles to in numba) in the last bit for a few per cent of arguments; NSGA-II's
SBX and mutation and the L_p of DC eq. 27 must give the reference's floats, so the compiled
NSGA-II / PSO call the loop numpy itself runs.
"""
import numpy as np
import pytest
from numba import njit

from motorde.kernels import dc_kernels as K
from motorde.optimisers.decision import lp_distance


@njit(cache=False)
def _np_power(fp, x, e):
    out = np.empty_like(x)
    K.np_power(fp, x, e, np.empty(1), out, x.shape[0])
    return out


@pytest.mark.parametrize("e", [-21.0, 1.0 / 21.0, 21.0, 2.0, 0.5, 1.0, 0.0, -1.0, 3.7, 1.0 / 3.0])
def test_np_power_is_numpys_power(e):
    r = np.random.default_rng(int(abs(e) * 1000))
    x = np.concatenate([r.random(20000) * 3.0, 1.0 + r.random(2000) * 1e3, 1.0 - r.random(2000) * 1e-6,
                        [0.0, -0.0, 1.0, np.inf, -np.inf, np.nan, 5e-324, 1e308, -2.0, -0.5]])
    fp = K.numpy_power_loop()
    with np.errstate(all="ignore"):  # 0 ** -21, (-2) ** 3.7: inf and NaN on both sides
        ref = np.power(x, e)
        assert np.array_equal(_np_power(fp, x, e), ref, equal_nan=True)
        # every length, so a partial SIMD block never differs from a full one
        for n in range(1, 20):
            assert np.array_equal(_np_power(fp, x[:n].copy(), e), np.power(x[:n], e), equal_nan=True)
        # the kernels batch only the variables they need, numpy powers the whole block: an element's
        # power must not depend on the length of the call or on its place in it
        one_by_one = np.array([np.power(x[i:i + 1], e)[0] for i in range(0, x.size, 37)])
        assert np.array_equal(one_by_one, ref[::37], equal_nan=True)


def test_the_loop_address_is_read_once_and_checked():
    assert K.numpy_power_loop() == K.numpy_power_loop() != 0


@pytest.mark.parametrize("eta", [2.0, 1.0, 3.0, 1.7])
def test_lp_distance_on_numpys_loop_equals_the_reference(eta):
    r = np.random.default_rng(int(eta * 10))
    J = r.random((60, 2)) * [3.0, 0.02]
    J[5] = [0.0, 0.0]
    idx = np.arange(60)
    out = np.empty(60)
    jmax = J.max(axis=0)
    K.lp_distance(J, idx, 60, 0.8, 0.2, eta, jmax[0], jmax[1], out, K.numpy_power_loop())
    assert np.array_equal(out, lp_distance(J, np.array([0.8, 0.2]), eta))

