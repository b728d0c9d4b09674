"""The NSGA-II ranking kernels of the Python on-line loop of Exp 4, under the names ``optimisers.nsga2``
imports (``engine: numba`` with ``dc_motor.closed_loop(..., whole_run=False)``, the engine before
Exp 4 was compiled whole, kept as benchmark baseline and test reference).

==========================  ==========================================================
kernel                      numpy reference
==========================  ==========================================================
``nondominated_rank``       ``optimisers.pareto.nondominated_sort``
``crowding_finite``         the per-objective loop of ``optimisers.nsga2.crowding_distance``
==========================  ==========================================================

Both return the reference's integers and floats (``tests/families/dc_motor/test_exp4_engines.py``). They
are defined in ``dc_kernels``, beside the whole-run engine whose crowding distance they share,
because numba's on-disk cache (``cache=True``) only checks the timestamp of the file a function is
defined in: compiled code calling into another file could keep stale machine code.
"""
from __future__ import annotations

from motorde.kernels.dc_kernels import crowding_finite, nondominated_rank

__all__ = ["crowding_finite", "nondominated_rank"]
