"""Scalar helpers shared by the kernels: numpy's powers without its CPU-dispatched loop, numpy's
NaN order, dominance for two objectives (Definition 4), and numpy's element-wise clip / maximum.

``x ** e`` compiles to a call of the C library's pow (numba has no SVML here: the warm-up checks
``numba.config.USING_SVML``), which does not depend on the CPU's vector width, whereas np.power
picks its loop by CPU (SVML on AVX-512). The numpy references call ``core.portable.power``
(np.float_power, the C library's pow, beyond the same special exponents), so reference and kernel
agree on every machine (docs/reproduction.md, "Same numbers on another machine").
"""
from __future__ import annotations

import numpy as np
from numba import njit

from motorde.kernels.dc.codes import JIT


@njit(**JIT)
def np_scalar_power(x: float, e: float) -> float:
    """``core.portable.power`` of one float: the C library's ``pow``, except the exponents -1, 0,
    0.5, 1, 2, which are the exact operations numpy's ``ndarray ** float`` uses for them
    (reciprocal, ones, sqrt, copy, square). Neither depends on the CPU (the module docstring).
    """
    if e == 2.0:
        return x * x
    if e == 0.5:
        return np.sqrt(x)
    if e == 1.0:
        return x
    if e == 0.0:
        return 1.0
    if e == -1.0:
        return 1.0 / x
    return x ** e


@njit(**JIT)
def power_into(x, e, out, n):
    """out[:n] = ``core.portable.power(x[:n], e)`` (x and out may be the same array)."""
    for t in range(n):
        out[t] = np_scalar_power(x[t], e)


@njit(**JIT)
def nan_last_less(a: float, b: float) -> bool:
    """``a < b`` in numpy's sort order, where NaN sorts after everything."""
    if np.isnan(a):
        return False
    if np.isnan(b):
        return True
    return a < b


@njit(**JIT)
def dominates2(a0: float, a1: float, b0: float, b1: float) -> bool:
    """Definition 4 for M = 2 (minimisation): a <= b componentwise and a < b somewhere."""
    return a0 <= b0 and a1 <= b1 and (a0 < b0 or a1 < b1)


@njit(**JIT)
def copy_row(A, i, B, j):
    """A[i] = B[j] element by element (a row assignment would build two refcounted views)."""
    for c in range(A.shape[1]):
        A[i, c] = B[j, c]


@njit(**JIT)
def np_clip(v, lo, hi):
    """np.clip of one element (NaN stays NaN)."""
    if v < lo:
        v = lo
    if v > hi:
        v = hi
    return v


@njit(**JIT)
def np_maximum(a, b):
    """np.maximum of one element: NaN if a is NaN (b is never NaN here)."""
    return a if (a >= b or np.isnan(a)) else b
