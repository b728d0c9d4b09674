"""The C library's sin, cos and atan2 as numpy ufuncs (``core.portable`` says why).

numba lowers ``math.sin`` and friends to calls of the C library's functions, one element at a
time (numba vectorises such calls only through Intel's SVML, which the warm-up checks is not in
use), so these give libm's floats on every CPU, where ``np.sin`` and ``np.arctan2`` may run a
vectorised loop chosen for the CPU.

Each ufunc is built (loaded from numba's cache) on its first use: a DC-motor run needs only
``sin``, the benchmarks ``cos`` and ``arctan2`` as well.
"""
from __future__ import annotations

import math

from numba import vectorize


def _sin(x):
    return math.sin(x)


def _cos(x):
    return math.cos(x)


def _arctan2(y, x):
    return math.atan2(y, x)


_UFUNCS = {"sin": (_sin, "float64(float64)"), "cos": (_cos, "float64(float64)"),
           "arctan2": (_arctan2, "float64(float64, float64)")}
__all__ = list(_UFUNCS)


def __getattr__(name: str):
    if name not in _UFUNCS:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    fn, sig = _UFUNCS[name]
    ufunc = vectorize([sig], cache=True)(fn)
    globals()[name] = ufunc  # later look-ups find it without this hook
    return ufunc
