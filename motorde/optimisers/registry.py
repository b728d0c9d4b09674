"""Population optimisers that can drive the on-line window loop, looked up by name.

Each factory takes the resolved dc_motor family config and the algorithm entry's
``params`` mapping and returns ``optimise(problem, pop, archive, rng) -> (pop, archive)``,
which runs the algorithm's generations from the initial population ``pop`` and, when
``archive`` is not None, folds every generation into it (Algorithm 1 line 25).
"""
from __future__ import annotations

from typing import Callable

# name -> (factory(cfg, params) -> optimise, params schema {key: Field})
ONLINE_OPTIMISERS: dict[str, tuple[Callable, dict]] = {}


def online_optimiser(name: str, cfg: dict, params: dict):
    factory, _ = ONLINE_OPTIMISERS[name]
    return factory(cfg, params)


def _register_builtin() -> None:
    # Imported here, after ONLINE_OPTIMISERS exists, so nsga2/pso never import this module back.
    from motorde.optimisers import nsga2, pso
    ONLINE_OPTIMISERS["nsga2"] = (nsga2.nsga2_factory, nsga2.PARAMS_SCHEMA)
    ONLINE_OPTIMISERS["pso"] = (pso.pso_factory, pso.PARAMS_SCHEMA)


_register_builtin()
