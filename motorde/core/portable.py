"""Elementwise functions whose floats do not depend on the CPU they run on.

numpy chooses some of its float64 loops by CPU when it is imported: on AVX-512 machines
``np.power``, ``np.arctan2`` and other transcendental functions run SVML's vectorised code, on
AVX2 machines the C library's, and ``np.tanh`` has a SIMD loop of numpy's own on AVX2. The two
differ in the last bit for a few per cent of arguments, and an evolutionary run amplifies one
such bit into another population (docs/reproduction.md, "Same numbers on another machine").
Everything that produces a stored result therefore takes its transcendental functions from
here, never from a CPU-dispatched numpy loop:

* ``power``: the C library's ``pow`` (``np.float_power``, whose float64 loop is plain ``pow`` on
  every CPU), except the exponents -1, 0, 0.5, 1 and 2, where it is the exact IEEE operation
  numpy's ``ndarray ** float`` uses (reciprocal, ones, sqrt, copy, square). Its compiled twin is
  ``kernels.dc.scalar.np_scalar_power``.
* ``sin``, ``cos``, ``arctan2`` (the ZDT3 and TNK benchmarks): the C library's, through the
  numba-compiled ufuncs of ``kernels.libm`` (this package imports nothing of the project).

The C library's functions are the same on every x86-64 CPU with AVX2 and FMA (glibc selects its
FMA variants there); on a CPU without FMA glibc runs other variants, which differ from those in
the last bit for ~0.1 % of arguments (measured, docs/reproduction.md).
"""
from __future__ import annotations

import numpy as np


def power(x, e: float) -> np.ndarray:
    """x ** e elementwise (x array-like, e a scalar), the same floats on every CPU."""
    x = np.asarray(x, dtype=float)
    e = float(e)
    if e == 2.0:
        return x * x
    if e == 0.5:
        return np.sqrt(x)
    if e == 1.0:
        return x.copy()
    if e == 0.0:
        return np.ones_like(x)
    if e == -1.0:
        return 1.0 / x
    return np.float_power(x, e)
