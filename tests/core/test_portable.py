"""``core.portable.power`` is the C library's pow beyond numpy's exact special exponents, and its
compiled twin ``dc_kernels.np_scalar_power`` gives the same floats (so reference and kernel agree
on every CPU, where np.power's loop is chosen by CPU)."""
import math

import numpy as np
import pytest
from numba import njit

from motorde.core.portable import power
from motorde.kernels import dc_kernels as K

EXPONENTS = [-21.0, 1.0 / 21.0, 21.0, 2.0, 0.5, 1.0, 0.0, -1.0, 3.7, 1.0 / 3.0, -1.5]


def _arguments(seed: int) -> np.ndarray:
    r = np.random.default_rng(seed)
    return np.concatenate([r.random(5000) * 3.0, 1.0 + r.random(500) * 1e3, 1.0 - r.random(500) * 1e-6,
                           [0.0, -0.0, 1.0, np.inf, -np.inf, np.nan, 5e-324, 1e308, -2.0, -0.5]])


@njit(cache=False)
def _kernel_power(x, e):
    out = np.empty_like(x)
    K.power_into(x, e, out, x.shape[0])
    return out


@pytest.mark.parametrize("e", EXPONENTS)
def test_power_is_libm_pow_or_the_exact_special_case(e):
    x = _arguments(int(abs(e) * 1000))
    x = x[(x > 1e-3) & (x < 1e3)]  # math.pow raises where C's pow overflows or gives NaN: checked below
    special = {2.0: x * x, 0.5: np.sqrt(x), 1.0: x, 0.0: np.ones_like(x), -1.0: 1.0 / x}
    want = special[e] if e in special else np.array([math.pow(v, e) for v in x.tolist()])
    assert np.array_equal(power(x, e), want)


def test_power_follows_c_pow_at_the_edges():
    with np.errstate(all="ignore"):
        assert power([0.0], -21.0)[0] == np.inf
        assert np.isnan(power([-2.0], 3.7)[0])
        assert power([np.inf], 1.0 / 21.0)[0] == np.inf
        assert np.isnan(power([np.nan], 21.0)[0]) and power([np.nan], 0.0)[0] == 1.0
        assert power([-0.0], -1.0)[0] == -np.inf


@pytest.mark.parametrize("e", EXPONENTS)
def test_kernel_power_is_the_reference(e):
    x = _arguments(7 + int(abs(e) * 100))
    with np.errstate(all="ignore"):
        assert np.array_equal(_kernel_power(x, e), power(x, e), equal_nan=True)
        # an element's power does not depend on its place or on the length of the call
        for n in range(1, 12):
            assert np.array_equal(_kernel_power(x[:n].copy(), e), power(x[:n], e), equal_nan=True)


def test_power_of_a_scalar_and_of_lists():
    assert power(2.0, 3.0) == math.pow(2.0, 3.0)
    assert np.array_equal(power([4.0, 9.0], 0.5), [2.0, 3.0])


# numpy's float64 loops that are chosen by CPU (SVML on AVX-512, numpy's own SIMD elsewhere);
# np.sqrt and the arithmetic operators are exact IEEE operations on every CPU
DISPATCHED = {"power", "exp", "expm1", "exp2", "log", "log2", "log10", "log1p", "sin", "cos", "tan", "arcsin",
              "arccos", "arctan", "arctan2", "sinh", "cosh", "tanh", "arcsinh", "arccosh", "arctanh", "cbrt",
              "hypot", "logaddexp", "logaddexp2"}
# where such a call cannot reach a stored result, and why
ALLOWED = {
    ("motorde/analysis/report.py", "exp"): "prints e**x of a fidelity score already computed, at 2 digits",
    ("motorde/families/cvt/calibration.py", "log"): "the calibration's residuals; its constants are "
                                                       "rounded into the configs by hand",
}


def test_no_result_goes_through_a_cpu_dispatched_numpy_loop():
    """Outside the numba kernels (where np.sin and friends compile to the C library's functions),
    motorde calls none of numpy's CPU-dispatched transcendental loops, except where ALLOWED says
    why that cannot reach a result; ``core.portable`` and ``kernels.libm`` stand in for them."""
    import ast
    from pathlib import Path

    root = Path(__file__).resolve().parents[2]
    found = set()
    for path in sorted((root / "motorde").rglob("*.py")):
        rel = path.relative_to(root).as_posix()
        if rel.startswith("motorde/kernels/"):
            continue
        for node in ast.walk(ast.parse(path.read_text())):
            if (isinstance(node, ast.Attribute) and node.attr in DISPATCHED and isinstance(node.value, ast.Name)
                    and node.value.id in ("np", "numpy")):
                found.add((rel, node.attr))
    assert found - set(ALLOWED) == set()
    assert set(ALLOWED) <= found, "an ALLOWED entry no longer exists: remove it"
