"""Loading and resolving experiment configs (YAML keys mirror the `motorde run` flags)."""
from __future__ import annotations

import copy
import difflib
import hashlib
import itertools
import json
import math
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from motorde.core import plugins
from motorde.core.errors import ConfigError
from motorde.core.loading import MAX_CONFIG_BYTES, MAX_YAML_DEPTH, MAX_YAML_NODES, parse_yaml, read_text  # noqa: F401
from motorde.core.schema import REQUIRED, Field, resolve
from motorde.families import FAMILY_MODULES, family_names, get_family
# the limits are re-exported here: config is where users look them up
from motorde.runner.limits import (MAX_NAME_LENGTH, MAX_RUN_BYTES, MAX_RUNS, MAX_STEPS,  # noqa: F401
                                        check_resolved_copy, check_run_bytes, check_time_grid)

# Keys that choose *how* runs execute, never *what* they compute: left out of every hash.
EXECUTION_KEYS = ("jobs", "backend", "scheduler", "scheduler_timeout", "out", "seeds", "description")
BACKENDS = ("loky", "threading", "sequential", "dask")

# Bump when a change to the code alters results, so cached runs are recomputed.
RESULTS_VERSION = 1


def common_schema(family_names: tuple[str, ...]) -> dict:
    return {
        "experiment": Field(str, REQUIRED, "Name of the experiment; results go to <out>/<experiment>/.",
                            check=_experiment_name_problem),
        "family": Field(str, "dc_motor", "Which model family the experiment belongs to.", choices=family_names),
        "description": Field(str, "", "Free text."),
        "seeds": Field(int, 30, "Number of independent runs; run i uses SeedSequence child i.", low=1, high=100000),
        "base_seed": Field(int, 20171029, "Entropy of the root SeedSequence (shared by all experiments, so "
                           "run i starts alike everywhere: common random numbers).", low=0),
        "jobs": Field(int, 1, "Parallel worker processes (joblib); -1 = all cores. Ignored by backend dask "
                      "(the cluster's threads decide).", low=-1, high=4096,
                      check=lambda n: "a positive number of workers, or -1 for all cores" if n == 0 else None),
        "backend": Field(str, "loky", "joblib backend.", choices=BACKENDS),
        "scheduler": Field(str, None, "Dask scheduler address for backend dask.", nullable=True),
        "scheduler_timeout": Field(float, 5.0, "Seconds to wait for the Dask scheduler before giving up "
                                   "(exit 2, one line).", low=0.1, high=3600.0),
        "out": Field(str, "results", "Results directory."),
        "algorithms": Field(list, REQUIRED, "Algorithms (and their variants) to run."),
        "sweep": Field(dict, {}, "Grid of config keys to sweep: {dotted.key: [values]}; every point of the "
                       "grid runs as experiment <experiment>__<key>=<value>... in its own folder."),
        "plugins": Field(list, [], "Plugin modules (or .py files) to import first, in every worker too; "
                         "with `motorde --plugin` (docs/plugins.md).", item=Field(str, REQUIRED)),
    }


def load_config_plugins(raw: dict) -> list[str]:
    """Import the plugins ``raw`` names (``plugins:``) and those of ``motorde --plugin`` (ConfigError
    for a malformed list, PluginError for a plugin that fails); returns the combined list, each once."""
    listed = raw.get("plugins", [])
    if listed is None:
        listed = []
    if not isinstance(listed, list) or not all(isinstance(s, str) and s for s in listed):
        raise ConfigError("plugins", listed, "a list of plugin module names or .py files")
    combined = list(dict.fromkeys([*listed, *plugins.requested()]))
    plugins.load(combined)
    return combined


def check_run_count(points: list["SweepPoint"]) -> None:
    """ConfigError when the batch has more than MAX_RUNS runs (counted without expanding them)."""
    total = 0
    for p in points:
        fam = get_family(p.cfg["family"])
        for a in p.cfg["algorithms"]:
            total += len(a["variants"]) * (1 if fam.deterministic(p.cfg, a["name"]) else p.cfg["seeds"])
        if total > MAX_RUNS:
            break
    if total > MAX_RUNS:
        raise ConfigError("seeds", points[0].cfg["seeds"], f"a batch of at most MAX_RUNS = {MAX_RUNS} runs "
                          f"(sweep points x variants x seeds; this one has more than {MAX_RUNS})")


def _experiment_name_problem(s: str) -> str | None:
    if len(s) > MAX_NAME_LENGTH:
        return f"a name of at most {MAX_NAME_LENGTH} characters (this one has {len(s)})"
    if s and s[0].isascii() and s[0].isalnum() and all(c.isascii() and (c.isalnum() or c in "-_.=") for c in s):
        return None
    return "a name of ASCII letters, digits, '-', '_', '.' or '=', starting with a letter or digit"


# --- loading: the bounded loader of motorde.core.loading (its limits re-exported here) ----------


def read_config_text(path: str | Path) -> str:
    """The text of a config file, refusing what is not a small regular text file (UserError)."""
    return read_text(path, "config")


def parse_config_text(text: str, where: str) -> Any:
    """Parse YAML text under the loader limits; UserError naming ``where`` on any problem."""
    return parse_yaml(text, where, "config")


def load_yaml(path: str | Path) -> dict:
    """A config file as a mapping (UserError / ConfigError on any problem, never a traceback)."""
    p = Path(path)
    data = parse_config_text(read_config_text(p), str(p))
    if not isinstance(data, dict):
        raise ConfigError("<config>", type(data).__name__, "a YAML mapping of keys at the top level")
    return data


def _resolve_one(raw: dict) -> dict:
    raw = dict(raw)
    raw["plugins"] = load_config_plugins(raw)  # before the family: a plugin may provide it
    fam_name = raw.get("family", "dc_motor")
    if not isinstance(fam_name, str) or fam_name not in FAMILY_MODULES:
        raise ConfigError("family", fam_name, "one of " + ", ".join(family_names()))
    fam = get_family(fam_name)
    schema = {**common_schema(family_names()), **fam.SCHEMA}
    cfg = resolve(schema, raw)
    if not cfg["plugins"]:  # absent when none: configs without plugins resolve (and hash) as before
        del cfg["plugins"]
    _check_names(cfg["algorithms"])
    cfg["algorithms"] = fam.resolve_algorithms(cfg["algorithms"])
    fam.check(cfg)
    if cfg["backend"] == "dask" and not cfg["scheduler"]:
        raise ConfigError("scheduler", cfg["scheduler"], "a Dask scheduler address such as tcp://host:8786 "
                          "(backend dask needs one: --scheduler or the scheduler key)")
    return cfg


def _check_names(entries: list) -> None:
    """Names in ``algorithms:`` must be strings before a family looks them up (YAML lets them be
    lists or mappings, which no lookup table can hash)."""
    for i, entry in enumerate(entries):
        if isinstance(entry, dict):
            if "name" in entry and not isinstance(entry["name"], str):
                raise ConfigError(f"algorithms[{i}].name", entry["name"], "an algorithm name (a string)")
            for j, v in enumerate(entry.get("variants") or [] if isinstance(entry.get("variants"), list) else []):
                if isinstance(v, dict) and "name" in v and not isinstance(v["name"], str):
                    raise ConfigError(f"algorithms[{i}].variants[{j}].name", v["name"], "a variant name (a string)")
        elif not isinstance(entry, str):
            raise ConfigError(f"algorithms[{i}]", entry, "an algorithm name or a mapping with key name")


def resolve_config(raw: dict) -> dict:
    """Validate a raw config (all families, sweep included) and fill in defaults. Raises ConfigError."""
    return resolve_points(raw)[0]


def resolve_points(raw: dict) -> tuple[dict, list["SweepPoint"]]:
    """Validate ``raw`` and expand its ``sweep:`` grid.

    Returns the resolved base config and the points to run: without a sweep, one point (the
    config itself, no labels); with one, every grid point, each resolved on its own.
    """
    raw = copy.deepcopy(raw)
    # resolved_config.yaml of a sweep point records its labels: informational, never part of a key
    if "sweep_point" in raw and isinstance(raw.get("sweep_point"), dict):
        raw.pop("sweep_point")
    cfg = _resolve_one(raw)
    points = expand_sweep(raw, cfg) if cfg["sweep"] else [SweepPoint(cfg["experiment"], {}, cfg)]
    check_run_count(points)
    return cfg, points


# --- parameter sweeps ---------------------------------------------------------------------------

NOT_SWEEPABLE = set(EXECUTION_KEYS) | {"experiment", "family", "sweep", "algorithms", "plugins"}
MAX_SWEEP_POINTS = 10_000  # each point is resolved on its own: ~1 ms each
_INDEXED = re.compile(r"^([A-Za-z_][A-Za-z0-9_]*)((?:\[\d+\])*)$")


@dataclass(frozen=True)
class SweepPoint:
    """One point of a sweep grid: its stable name, the swept values (by canonical key), its config."""

    name: str
    labels: dict
    cfg: dict


def _leaves(schema: dict, prefix: str = "") -> dict[str, Field]:
    out = {}
    for key, spec in schema.items():
        full = f"{prefix}.{key}" if prefix else key
        if isinstance(spec, Field):
            out[full] = spec
        else:
            out.update(_leaves(spec, full))
    return out


def canonical_sweep_key(key: Any, schema: dict) -> str:
    """The dotted path a swept key stands for (raises ConfigError naming ``sweep.<key>``).

    Accepted: a dotted schema key (``optimiser.CR``), a leaf name that is unique in the schema
    (``u_max`` -> ``controller.u_max``), ``F``/``K`` (every variant of algorithm mde), or an
    indexed path into the algorithms list (``algorithms[0].variants[2].F``).
    """
    path = f"sweep.{key}"
    if not isinstance(key, str) or not key:
        raise ConfigError(path, key, "a config key such as optimiser.CR")
    leaves = {k: f for k, f in _leaves(schema).items() if k.split(".")[0] not in NOT_SWEEPABLE}
    if key in ("F", "K"):
        return key
    if key in leaves:
        return key
    first = key.split(".")[0]
    if key.startswith("algorithms["):
        parts = key.split(".")
        if all(_INDEXED.match(p) for p in parts):
            return key
        raise ConfigError(path, "(unknown key)", "an indexed path such as algorithms[0].variants[1].F")
    if first in NOT_SWEEPABLE or key in NOT_SWEEPABLE:
        raise ConfigError(path, "(not sweepable)", "a key that changes results; " + ", ".join(
            sorted(k for k in NOT_SWEEPABLE if k != "algorithms")) + " cannot be swept (algorithms: "
            "use an indexed path such as algorithms[0].variants[1].F)")
    by_leaf = [k for k in leaves if k.split(".")[-1] == key]
    if len(by_leaf) == 1:
        return by_leaf[0]
    if len(by_leaf) > 1:
        raise ConfigError(path, "(ambiguous key)", "one of " + ", ".join(sorted(by_leaf)))
    near = difflib.get_close_matches(key, list(leaves) + ["F", "K"], n=1, cutoff=0.5)
    hint = f"did you mean '{near[0]}'? " if near else ""
    raise ConfigError(path, "(unknown key)", hint + "a dotted config key such as optimiser.CR, "
                      "controller.u_max, F or algorithms[0].variants[0].F")


def _uses_k(name) -> bool:
    from motorde.optimisers.de_variants import VARIANTS

    return name in VARIANTS and VARIANTS[name].uses_K


def _set_path(raw: dict, key: str, value: Any, where: str) -> None:
    """Put ``value`` at ``key`` in the raw config (creating missing sections)."""
    if key in ("F", "K"):
        hits = 0
        for entry in raw.get("algorithms") or []:
            if isinstance(entry, dict) and entry.get("name") == "mde" and isinstance(entry.get("variants"), list):
                for v in entry["variants"]:
                    # K only where the variant has one (a K elsewhere is a config error)
                    if isinstance(v, dict) and (key == "F" or _uses_k(v.get("name"))):
                        v[key] = value
                        hits += 1
        if not hits:
            raise ConfigError(where, "(nothing to sweep)", f"{key} applies to the variants of algorithm mde"
                              + (" that have a K (current-to-*)" if key == "K" else "") + "; this config has none")
        return
    steps: list = []
    for part in key.split("."):
        m = _INDEXED.match(part)
        if not m:
            raise ConfigError(where, "(unknown key)", "a dotted config key")
        steps.append(m.group(1))
        steps.extend(int(i) for i in re.findall(r"\[(\d+)\]", m.group(2)))
    node: Any = raw
    for i, step in enumerate(steps[:-1]):
        nxt = steps[i + 1]
        if isinstance(step, int):
            if not isinstance(node, list) or step >= len(node):
                raise ConfigError(where, "(no such entry)", f"an index below {len(node) if isinstance(node, list) else 0}"
                                  f" at {'.'.join(map(str, steps[:i + 1]))}")
            if isinstance(node[step], str) and not isinstance(nxt, int):
                node[step] = {"name": node[step]}
            node = node[step]
        else:
            if not isinstance(node, dict):
                raise ConfigError(where, "(no such entry)", f"a mapping at {step}")
            if step not in node or node[step] is None:
                if isinstance(nxt, int):
                    raise ConfigError(where, "(no such entry)", f"a list at {step}")
                node[step] = {}
            node = node[step]
    last = steps[-1]
    if isinstance(last, int):
        if not isinstance(node, list) or last >= len(node):
            raise ConfigError(where, "(no such entry)", "an existing list index")
        node[last] = value
    elif isinstance(node, dict):
        node[last] = value
    else:
        raise ConfigError(where, "(no such entry)", f"a mapping holding {last}")


def value_slug(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)
    if isinstance(value, (list, tuple)):
        return "_".join(value_slug(v) for v in value)
    return str(value)


def _safe(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._=-]", "-", text)


def point_name(experiment: str, items: list[tuple[str, Any]]) -> str:
    """Stable, filesystem-safe name of a sweep point: experiment__key=value__key=value."""
    name = _safe("__".join([experiment] + [f"{k}={value_slug(v)}" for k, v in items]))
    if len(name) > MAX_NAME_LENGTH:
        name = name[:MAX_NAME_LENGTH - 20] + "__" + hashlib.sha256(name.encode()).hexdigest()[:12]
    return name


def expand_sweep(raw: dict, base: dict) -> list[SweepPoint]:
    fam = get_family(base["family"])
    schema = {**common_schema(family_names()), **fam.SCHEMA}
    sweep = raw["sweep"]
    keys, canon, grids = [], [], []
    for key, values in sweep.items():
        where = f"sweep.{key}"
        ck = canonical_sweep_key(key, schema)
        if ck in canon:
            raise ConfigError(where, "(duplicate)", f"each key once (already swept as {keys[canon.index(ck)]})")
        if not isinstance(values, list) or not values:
            raise ConfigError(where, values, "a non-empty list of values, e.g. [0.5, 0.8]")
        blobs = [json.dumps(v, sort_keys=True, default=str) for v in values]
        if len(set(blobs)) != len(blobs):
            raise ConfigError(where, values, "distinct values")
        for v in values:  # each value on its own first: the clearest message
            trial = copy.deepcopy(raw)
            trial.pop("sweep", None)
            _set_path(trial, ck, v, where)
            try:
                _resolve_one(trial)
            except ConfigError as exc:
                inner = "" if exc.path == ck else f"{exc.path}: "
                raise ConfigError(where, v, inner + exc.allowed) from None
        keys.append(key)
        canon.append(ck)
        grids.append(values)
    n = math.prod(len(g) for g in grids)
    if n > MAX_SWEEP_POINTS:
        raise ConfigError("sweep", f"{n} points", f"at most {MAX_SWEEP_POINTS} grid points")
    points, names = [], set()
    for combo in itertools.product(*grids):
        trial = copy.deepcopy(raw)
        trial.pop("sweep", None)
        for ck, v in zip(canon, combo):
            _set_path(trial, ck, v, f"sweep.{ck}")
        name = point_name(base["experiment"], list(zip(keys, combo)))
        try:
            cfg = _resolve_one(trial)
        except ConfigError as exc:
            raise ConfigError("sweep", name, f"every grid point valid; this one fails with {exc}") from None
        if name in names:
            raise ConfigError("sweep", name, "values whose names differ (two points share this name)")
        names.add(name)
        cfg["experiment"] = name
        points.append(SweepPoint(name, dict(zip(canon, combo)), cfg))
    return points


def stable_hash(obj: Any) -> str:
    blob = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


_LATE_DEFAULTS: dict[tuple[int, tuple[str, ...]], dict[str, Any]] = {}


def _late_defaults(schema: dict, late: tuple[str, ...]) -> dict[str, Any]:
    """The schema defaults of the dotted keys ``late``, computed once per family schema."""
    key = (id(schema), late)
    if key not in _LATE_DEFAULTS:
        leaves = _leaves(schema)
        _LATE_DEFAULTS[key] = {k: leaves[k].default for k in late}
    return _LATE_DEFAULTS[key]


def hashed_settings(cfg: dict) -> dict:
    """``cfg`` as run keys and config hashes see it: a family's ``LATE_OPTIONS`` (options added
    after results were committed, dotted keys) are left out while they sit at the value the runs
    before them had: their schema default, or the family's ``LATE_OPTION_VALUES`` entry where the
    default is a new behaviour (``optimiser.index_sampler``: argsort before issue 26). So adding an
    option never invalidates stored runs, and a changed default gives new run keys. Any other value
    of such an option, from the file, a base, an overlay or ``--set``, is hashed like every other key."""
    fam = get_family(cfg.get("family", "dc_motor"))
    late = getattr(fam, "LATE_OPTIONS", ())
    late_params = getattr(fam, "LATE_PARAMS", {})
    if late_params and isinstance(cfg.get("algorithms"), list):
        algs = [{**a, "params": hashed_params(fam, a.get("name"), a["params"])}
                if isinstance(a, dict) and isinstance(a.get("params"), dict) else a for a in cfg["algorithms"]]
        if any(x is not y for x, y in zip(algs, cfg["algorithms"])):
            cfg = {**cfg, "algorithms": algs}
    if not late:
        return cfg
    # Only the mappings on the way to a removed leaf are copied; everything else is shared with
    # ``cfg`` (read-only: the result is only hashed). A deep copy of the whole config here was
    # most of the cost of planning a large batch, since every run key calls this.
    out = dict(cfg)
    defaults = {**_late_defaults(fam.SCHEMA, tuple(late)), **getattr(fam, "LATE_OPTION_VALUES", {})}
    for key in late:
        *sections, leaf = key.split(".")
        node = out
        for part in sections:
            node = node.get(part) if isinstance(node, dict) else None
        if not (isinstance(node, dict) and leaf in node and node[leaf] == defaults[key]):
            continue
        node = out
        for part in sections:
            node[part] = dict(node[part])
            node = node[part]
        del node[leaf]
    return out


def used_plugins(cfg: dict, algorithm: dict | None = None, variant: dict | None = None) -> dict[str, str]:
    """{plugin: version} of the plugins a run of ``cfg`` (or of its ``algorithm``/``variant``) uses:
    those the config names (``plugins:``, ``--plugin``), and the ones that registered its family,
    algorithm or variant (an installed plugin need not be named). Empty for motorde's own."""
    names = [plugins.module_name(s) for s in cfg.get("plugins", [])]
    wanted = [("family", cfg.get("family", "dc_motor"))]
    entries = [algorithm] if algorithm is not None else cfg.get("algorithms", [])
    for a in entries:
        wanted.append(("optimiser", a["name"]))
        for v in [variant] if variant is not None else a.get("variants", []):
            wanted.append(("variant", v["name"]))
    fam = get_family(cfg.get("family", "dc_motor"))
    if hasattr(fam, "used_names"):  # e.g. the plant and controller a generic family's config names
        wanted += list(fam.used_names(cfg))
    names += [o for kind, n in wanted if (o := plugins.owner(kind, n)) not in (None, plugins.BUILTIN)]
    versions = plugins.loaded()
    return {n: versions.get(n, "unknown") for n in sorted(set(names))}


def hashed_params(fam, name: Any, params: dict) -> dict:
    """An algorithm entry's ``params`` as run keys see them: the family's ``LATE_PARAMS[name]``
    (params added after results were committed) left out while at their default; ``params``
    itself when nothing is left out."""
    late = getattr(fam, "LATE_PARAMS", {}).get(name) if isinstance(name, str) else None
    if not late or not any(k in params and params[k] == v for k, v in late.items()):
        return params
    return {k: v for k, v in params.items() if not (k in late and v == late[k])}


def config_hash(cfg: dict) -> str:
    """Hash of everything that can change results (execution-only keys removed). The plugins
    count by name and version, and only when there are any (configs without keep their hash)."""
    core = {k: v for k, v in hashed_settings(cfg).items() if k not in EXECUTION_KEYS + ("plugins",)}
    used = used_plugins(cfg)
    if used:
        core["plugins"] = used
    return stable_hash({"results_version": RESULTS_VERSION, **core})[:16]


def flatten(d: dict | None, prefix: str = "") -> dict:
    """Nested mappings as dotted keys: {'a': {'b': 1}} -> {'a.b': 1} (None -> {})."""
    out = {}
    for k, v in (d or {}).items():
        key = f"{prefix}.{k}" if prefix else str(k)
        if isinstance(v, dict):
            out.update(flatten(v, key))
        else:
            out[key] = v
    return out
