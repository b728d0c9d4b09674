"""The NSGA-II ranking kernels of the Python on-line loop of Exp 4, under the names ``optimisers.nsga2``
imports (``engine: numba`` with ``dc_motor.closed_loop(..., whole_run=False)``, the engine before
Exp 4 was compiled whole, kept as benchmark baseline and test reference).

==========================  ==========================================================
kernel                      numpy reference
==========================  ==========================================================
``nondominated_rank``       ``optimisers.pareto.nondominated_sort``
``crowding_finite``         the per-objective loop of ``optimisers.nsga2.crowding_distance``
==========================  ==========================================================

Both return the reference's integers and floats (``tests/families/dc_motor/test_exp4_engines.py``).
They are defined in ``dc.nsga2``, beside the whole-run NSGA-II whose crowding distance they share.
"""
from __future__ import annotations

from motorde.kernels.dc.nsga2 import crowding_finite, nondominated_rank

__all__ = ["crowding_finite", "nondominated_rank"]
