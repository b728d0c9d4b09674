"""Loading and resolving experiment configs (YAML keys mirror the `motorde run` flags)."""
from __future__ import annotations

import copy
import hashlib
import json
from pathlib import Path
from typing import Any

import yaml

from motorde.core.errors import ConfigError, UserError
from motorde.experiments.families import FAMILY_MODULES, get_family
from motorde.experiments.schema import REQUIRED, Field, resolve

# Keys that choose *how* runs execute, never *what* they compute: left out of every hash.
EXECUTION_KEYS = ("jobs", "backend", "scheduler", "out", "seeds", "description")
BACKENDS = ("loky", "threading", "sequential", "dask")

# Bump when a change to the code alters results, so cached runs are recomputed.
RESULTS_VERSION = 1


def common_schema(family_names: tuple[str, ...]) -> dict:
    return {
        "experiment": Field(str, REQUIRED, "Name of the experiment; results go to <out>/<experiment>/.",
                            check=lambda s: None if s and all(c.isalnum() or c in "-_." for c in s)
                            else "a name of letters, digits, '-', '_' or '.'"),
        "family": Field(str, "dc_motor", "Which model family the experiment belongs to.", choices=family_names),
        "description": Field(str, "", "Free text."),
        "seeds": Field(int, 30, "Number of independent runs; run i uses SeedSequence child i.", low=1, high=100000),
        "base_seed": Field(int, 20171029, "Entropy of the root SeedSequence (shared by all experiments, so "
                           "run i starts alike everywhere: common random numbers).", low=0),
        "jobs": Field(int, 1, "Parallel worker processes (joblib); -1 = all cores.", low=-1, high=4096),
        "backend": Field(str, "loky", "joblib backend.", choices=BACKENDS),
        "scheduler": Field(str, None, "Dask scheduler address for backend dask.", nullable=True),
        "out": Field(str, "results", "Results directory."),
        "algorithms": Field(list, REQUIRED, "Algorithms (and their variants) to run."),
        "sweep": Field(dict, {}, "Grid of config keys to sweep: {dotted.key: [values]}."),
    }


def load_yaml(path: str | Path) -> dict:
    p = Path(path)
    if not p.exists():
        raise UserError(f"config {p}: file not found")
    if p.is_dir():
        raise UserError(f"config {p}: is a directory, expected a YAML file")
    try:
        data = yaml.safe_load(p.read_text())
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f" (line {mark.line + 1}, column {mark.column + 1})" if mark else ""
        raise UserError(f"config {p}: not valid YAML{where}") from None
    except UnicodeDecodeError:
        raise UserError(f"config {p}: not a text file") from None
    if not isinstance(data, dict):
        raise ConfigError("<config>", type(data).__name__, "a YAML mapping of keys at the top level")
    return data


def resolve_config(raw: dict) -> dict:
    """Validate a raw config (all families) and fill in defaults. Raises ConfigError."""
    raw = copy.deepcopy(raw)
    fam_name = raw.get("family", "dc_motor")
    if fam_name not in FAMILY_MODULES:
        raise ConfigError("family", fam_name, "one of " + ", ".join(FAMILY_MODULES))
    fam = get_family(fam_name)
    schema = {**common_schema(tuple(FAMILY_MODULES)), **fam.SCHEMA}
    cfg = resolve(schema, raw)
    cfg["algorithms"] = fam.resolve_algorithms(cfg["algorithms"])
    fam.check(cfg)
    return cfg


def stable_hash(obj: Any) -> str:
    blob = json.dumps(obj, sort_keys=True, separators=(",", ":"), default=str)
    return hashlib.sha256(blob.encode()).hexdigest()


def config_hash(cfg: dict) -> str:
    """Hash of everything that can change results (execution-only keys removed)."""
    core = {k: v for k, v in cfg.items() if k not in EXECUTION_KEYS}
    return stable_hash({"results_version": RESULTS_VERSION, **core})[:16]
