"""Population optimisers that can drive the on-line window loop, looked up by name.

Each factory takes the resolved dc_motor family config and the algorithm entry's
``params`` mapping and returns ``optimise(problem, pop, archive, rng) -> (pop, archive)``,
which runs the algorithm's generations from the initial population ``pop`` and, when
``archive`` is not None, folds every generation into it (Algorithm 1 line 25).

An algorithm registers its settings dataclass, its ``optimise(problem, pop, archive, rng,
settings)`` function and its params schema; the settings are built the same way for all of
them, from ``optimiser.{NP, G_max, violation_measure, engine}`` plus the entry's ``params``.
"""
from __future__ import annotations

from dataclasses import fields, is_dataclass
from typing import Callable, NamedTuple

from motorde.core import plugins
from motorde.core.errors import UserError
from motorde.core.schema import Field


class OnlineOptimiser(NamedTuple):
    settings_cls: type
    optimise: Callable  # optimise(problem, pop, archive, rng, settings) -> (pop, archive)
    params_schema: dict  # {key: Field} accepted under the algorithm entry's ``params``


ONLINE_OPTIMISERS: plugins.Registry = plugins.Registry("optimiser")
# the names the families handle themselves (MDE and the baselines), never a registry entry
RESERVED = ("mde", "oracle", "nominal", "goal_attainment")
SETTINGS_FIELDS = ("NP", "G_max", "violation_measure", "engine")


def register_optimiser(name: str, settings_cls: type, optimise: Callable, params_schema: dict | None = None) -> None:
    """Add on-line optimiser ``name`` (docs/plugins.md, "An on-line optimiser").

    ``settings_cls``: a dataclass with fields NP, G_max, violation_measure and engine (the
    shared ``optimiser:`` settings) plus one per key of ``params_schema`` ({key: Field}, what
    the algorithm entry's ``params`` accepts, each with its default); ``optimise(problem, pop,
    archive, rng, settings) -> (pop, archive)`` runs the generations of one window. UserError
    if the name is taken or the pieces do not fit together."""
    schema = dict(params_schema or {})
    if name in RESERVED:
        raise UserError(f"optimiser {name!r}: a name motorde reserves ({', '.join(RESERVED)})")
    if not is_dataclass(settings_cls):
        raise UserError(f"optimiser {name!r}: settings_cls {settings_cls!r} is not a dataclass")
    have = {f.name for f in fields(settings_cls)}
    missing = [k for k in SETTINGS_FIELDS + tuple(schema) if k not in have]
    if missing:
        raise UserError(f"optimiser {name!r}: settings_cls {settings_cls.__name__} has no field "
                        f"{', '.join(missing)} (it needs {', '.join(SETTINGS_FIELDS)} and one per params key)")
    bad = [k for k, f in schema.items() if not isinstance(f, Field)]
    if bad:
        raise UserError(f"optimiser {name!r}: params_schema[{bad[0]!r}] is not a motorde Field")
    if not callable(optimise):
        raise UserError(f"optimiser {name!r}: optimise is not callable")
    ONLINE_OPTIMISERS.register(name, OnlineOptimiser(settings_cls, optimise, schema))


def settings_for(name: str, cfg: dict, params: dict):
    """The settings dataclass of algorithm ``name``: ``optimiser.{NP, G_max, violation_measure,
    engine}`` (engine numpy when absent), the entry's ``params``, and, for a settings class with
    such fields, the definition of "best" (``optimiser.ranking``, ``decision.weights``,
    ``decision.eta``; PSO's ``leader: best``)."""
    if name not in ONLINE_OPTIMISERS:  # a worker: the installed plugins are imported on first use
        plugins.load_entry_points()
    entry = ONLINE_OPTIMISERS[name]
    o = cfg["optimiser"]
    have = {f.name for f in fields(entry.settings_cls)}
    best = {}
    if "ranking" in have and "ranking" in o:
        best["ranking"] = o["ranking"]
    if "lp_weights" in have and "decision" in cfg:
        best["lp_weights"] = tuple(float(w) for w in cfg["decision"]["weights"])
        best["lp_eta"] = float(cfg["decision"]["eta"])
    return entry.settings_cls(NP=o["NP"], G_max=o["G_max"], violation_measure=o["violation_measure"],
                              engine=o.get("engine", "numpy"), **best,
                              **{k: params[k] for k in entry.params_schema if k in params})


def online_optimiser(name: str, cfg: dict, params: dict):
    """``optimise(problem, pop, archive, rng)`` for algorithm ``name`` (:func:`settings_for`)."""
    settings = settings_for(name, cfg, params)
    entry = ONLINE_OPTIMISERS[name]
    return lambda problem, pop, archive, rng: entry.optimise(problem, pop, archive, rng, settings)


def _register_builtin() -> None:
    # Imported here, after ONLINE_OPTIMISERS exists, so nsga2/pso never import this module back.
    from motorde.optimisers import nsga2, pso
    ONLINE_OPTIMISERS.register("nsga2", OnlineOptimiser(nsga2.NSGA2Settings, nsga2.nsga2_optimise, nsga2.PARAMS_SCHEMA),
                               builtin=True)
    ONLINE_OPTIMISERS.register("pso", OnlineOptimiser(pso.PSOSettings, pso.pso_optimise, pso.PARAMS_SCHEMA),
                               builtin=True)


_register_builtin()
