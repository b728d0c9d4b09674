"""The DC-motor paper's experiments (Exp 1-4) as a runner family."""
from __future__ import annotations

from motorde.core.errors import ConfigError
from motorde.core.schema import algorithm_entries, resolve
from motorde.families.dc_motor import loop as dc_motor
from motorde.optimisers import registry
from motorde.optimisers.de_config import resolve_de_variants
from motorde.optimisers.de_variants import compiled, min_population

SCHEMA = dc_motor.SCHEMA
# options added after results/ was committed: left out of run keys while at their default
# (``config.hashed_settings``), so the committed runs keep their keys
LATE_OPTIONS = ("memory.cap", "memory.nds_count", "optimiser.index_sampler", "optimiser.dir_order")
# late options whose runs before the option existed had another value than today's default: at
# that value they are left out of run keys (so the committed runs made with it keep their keys)
LATE_OPTION_VALUES = {"optimiser.index_sampler": "argsort"}
# algorithm params added after results/ was committed, left out of run keys and config hashes
# while at their schema default in the same way (``config.hashed_settings``, ``store.run_key``)
LATE_PARAMS = {alg: {k: registry.ONLINE_OPTIMISERS[alg].params_schema[k].default for k in keys}
               for alg, keys in {"nsga2": ("constraint_handling",),
                                 "pso": ("constraint_handling", "form", "w_start", "w_end", "topology",
                                         "leader")}.items()}
BUILTIN = ("mde",) + dc_motor.BASELINES


def algorithm_names() -> tuple[str, ...]:
    return BUILTIN + tuple(registry.ONLINE_OPTIMISERS)


def resolve_algorithms(entries: list) -> list[dict]:
    """Validate ``algorithms:``; each entry -> {name, variants: [{name, F, K}], params}."""
    names = algorithm_names()
    out = []
    for path, name, entry in algorithm_entries(entries, names, lambda _: {"name", "variants", "params"}):
        if name == "mde":
            resolved = resolve_de_variants(entry.get("variants"), path)
            if entry.get("params"):  # only the resolved form's empty params (DE settings live in optimiser:)
                raise ConfigError(f"{path}.params", entry["params"], "no params for algorithm mde "
                                  "(its settings are under optimiser:)")
            out.append({"name": name, "variants": resolved, "params": {}})
        else:
            if "variants" in entry and entry["variants"] != [{"name": name}]:  # [{name}]: resolved_config.yaml
                raise ConfigError(f"{path}.variants", entry["variants"], f"no variants for algorithm {name}")
            params = entry.get("params", {})
            if name in registry.ONLINE_OPTIMISERS:
                params = resolve(registry.ONLINE_OPTIMISERS[name].params_schema, params, f"{path}.params")
            elif params:
                raise ConfigError(f"{path}.params", params, f"no params for algorithm {name}")
            out.append({"name": name, "variants": [{"name": name}], "params": params})
    return out


def check(cfg: dict) -> None:
    dc_motor.check(cfg)
    check_variants(cfg)


def check_variants(cfg: dict, whole_run_compiled: bool = True) -> None:
    """Each mde variant can run: NP large enough for its distinct indices, and (``whole_run_compiled``:
    numba runs the DE itself) a compiled kernel for it when ``optimiser.engine`` is numba. Also the
    generic on-line family's check, whose compiled engine evaluates windows only."""
    NP = cfg["optimiser"]["NP"]
    for a, entry in enumerate(cfg["algorithms"]):
        if entry["name"] != "mde":
            continue
        for j, v in enumerate(entry["variants"]):
            if whole_run_compiled and cfg["optimiser"]["engine"] == "numba" and not compiled(v["name"]):
                raise ConfigError("optimiser.engine", "numba", f"numpy for variant {v['name']} (a plugin's DE "
                                  f"variant has no compiled kernel; algorithms[{a}].variants[{j}])")
            need = min_population(v["name"])
            if NP < need:
                raise ConfigError("optimiser.NP", NP, f"at least {need} for variant {v['name']} "
                                  f"(algorithms[{a}].variants[{j}])")


def deterministic(cfg: dict, algorithm: str) -> bool:
    """The baselines (oracle, nominal) use no random numbers unless measurement noise is on."""
    return algorithm in dc_motor.BASELINES and not any(cfg["plant"]["noise_std"])


def execute(cfg: dict, algorithm: dict, variant: dict, seed: int) -> tuple[dict, dict]:
    merged = dict(variant)
    if algorithm["params"]:
        merged = {**variant, "params": algorithm["params"]}
    res = dc_motor.closed_loop(cfg, algorithm["name"], merged, seed, cfg["base_seed"])
    return res.row, res.arrays
