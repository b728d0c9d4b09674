"""Expand a config into runs, execute them over joblib, cache and collect results.

Layout of ``<out>/<experiment>/``:
  runs/<run_id>.json   one tidy result row per run (written atomically)
  runs/<run_id>.npz    that run's arrays (trajectories, per-window diagnostics, front)
  runs.csv             every finished run of the current config, rebuilt after each batch
  resolved_config.yaml the config with every default filled in

A run is identified by a hash of everything that can change its result (the resolved family
settings, the algorithm entry, the variant, the seed index, the base seed); ``--out``,
``--jobs`` and ``--backend`` are not part of it. Finished runs are skipped unless ``force``.
"""
from __future__ import annotations

import contextlib
import fcntl
import io
import json
import os
import subprocess
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterator

import numpy as np
import pandas as pd
import yaml

import motorde
from motorde.core.errors import UserError
from motorde.experiments.config import (EXECUTION_KEYS, RESULTS_VERSION, config_hash, load_yaml,
                                        resolve_config, stable_hash)
from motorde.experiments.families import get_family

COMMON_COLUMNS = ["experiment", "algorithm", "variant", "seed"]
PROVENANCE_COLUMNS = ["motorde_version", "git_commit", "config_hash", "run_key"]
TIMING_COLUMNS = ["wall_seconds"]


@dataclass(frozen=True)
class RunSpec:
    experiment: str
    family: str
    algorithm: dict
    variant: dict
    seed: int
    key: str

    @property
    def run_id(self) -> str:
        slug = self.variant["name"].replace("/", "-")
        return f"{self.algorithm['name']}__{slug}__s{self.seed:03d}__{self.key[:12]}"


def run_key(cfg: dict, algorithm: dict, variant: dict, seed: int) -> str:
    settings = {k: v for k, v in cfg.items() if k not in EXECUTION_KEYS + ("algorithms", "experiment", "sweep")}
    alg = {"name": algorithm["name"], "params": algorithm.get("params", {})}
    return stable_hash({"v": RESULTS_VERSION, "settings": settings, "algorithm": alg, "variant": variant,
                        "seed": int(seed)})


def expand(cfg: dict, n_seeds: int | None = None, variants: list[str] | None = None) -> list[RunSpec]:
    """All runs of ``cfg``: algorithm x variant x seed, deterministic algorithms once."""
    fam = get_family(cfg["family"])
    n = cfg["seeds"] if n_seeds is None else n_seeds
    if variants:
        known = {v["name"] for a in cfg["algorithms"] for v in a["variants"]}
        unknown = [v for v in variants if v not in known]
        if unknown:
            raise UserError(f"--variant: {unknown[0]!r} is not in this config; allowed: {', '.join(sorted(known))}")
    specs = []
    for alg in cfg["algorithms"]:
        has_variants = len(alg["variants"]) > 1 or alg["variants"][0]["name"] != alg["name"]
        for var in alg["variants"]:
            if variants and has_variants and var["name"] not in variants:
                continue
            seeds = [0] if fam.deterministic(cfg, alg["name"]) else range(n)
            for s in seeds:
                specs.append(RunSpec(cfg["experiment"], cfg["family"], alg, var, int(s),
                                     run_key(cfg, alg, var, s)))
    return specs


def git_commit() -> str:
    try:
        here = Path(__file__).resolve().parent
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5)
        if out.returncode == 0:
            dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                                   capture_output=True, text=True, timeout=5).stdout.strip()
            return out.stdout.strip()[:12] + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write via a temp file in the same folder, then os.replace: readers never see half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name + ".", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise


def _json_default(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, np.bool_):
        return bool(o)
    raise TypeError(type(o))


def execute_run(cfg: dict, spec: RunSpec, exp_dir: str, provenance: dict) -> dict:
    """Worker entry point: run one spec, write its npz then its json (the json marks it done)."""
    fam = get_family(spec.family)
    row, arrays = fam.execute(cfg, spec.algorithm, spec.variant, spec.seed)
    full = {"experiment": spec.experiment, "algorithm": spec.algorithm["name"], "variant": spec.variant["name"],
            "seed": spec.seed, **row, **provenance, "run_key": spec.key}
    runs = Path(exp_dir) / "runs"
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    atomic_write_bytes(runs / f"{spec.run_id}.npz", buf.getvalue())
    atomic_write_bytes(runs / f"{spec.run_id}.json",
                       json.dumps(full, default=_json_default, allow_nan=True).encode())
    return full


@contextlib.contextmanager
def locked(exp_dir: Path) -> Iterator[None]:
    """Exclusive lock on the experiment folder while runs.csv is rebuilt (concurrent runs)."""
    exp_dir.mkdir(parents=True, exist_ok=True)
    with open(exp_dir / ".lock", "a+") as fh:
        fcntl.flock(fh, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(fh, fcntl.LOCK_UN)


def collect(cfg: dict, exp_dir: Path) -> pd.DataFrame:
    """Rows of every stored run whose key matches the current config."""
    rows = []
    for path in sorted((exp_dir / "runs").glob("*.json")):
        try:
            row = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError):
            continue
        alg = next((a for a in cfg["algorithms"] if a["name"] == row.get("algorithm")), None)
        if alg is None:
            continue
        var = next((v for v in alg["variants"] if v["name"] == row.get("variant")), None)
        if var is None or row.get("run_key") != run_key(cfg, alg, var, int(row.get("seed", -1))):
            continue
        rows.append(row)
    if not rows:
        return pd.DataFrame(columns=COMMON_COLUMNS)
    df = pd.DataFrame(rows)
    alg_order = {a["name"]: i for i, a in enumerate(cfg["algorithms"])}
    var_order = {v["name"]: j for a in cfg["algorithms"] for j, v in enumerate(a["variants"])}
    df = df.assign(_a=df["algorithm"].map(alg_order), _v=df["variant"].map(var_order))
    df = df.sort_values(["_a", "_v", "seed"]).drop(columns=["_a", "_v"]).reset_index(drop=True)
    first = COMMON_COLUMNS + [c for c in df.columns if c not in COMMON_COLUMNS + PROVENANCE_COLUMNS + TIMING_COLUMNS]
    return df[first + [c for c in TIMING_COLUMNS + PROVENANCE_COLUMNS if c in df.columns]]


def write_runs_csv(cfg: dict, exp_dir: Path) -> pd.DataFrame:
    with locked(exp_dir):
        df = collect(cfg, exp_dir)
        atomic_write_bytes(exp_dir / "runs.csv", df.to_csv(index=False).encode())
        resolved = {k: v for k, v in cfg.items() if k not in ("out",)}
        atomic_write_bytes(exp_dir / "resolved_config.yaml",
                           yaml.safe_dump(resolved, sort_keys=False).encode())
    return df


@dataclass
class BatchReport:
    experiment: str
    out_dir: Path
    total: int
    skipped: int
    executed: int
    frame: pd.DataFrame
    wall_seconds: float
    failures: list = field(default_factory=list)


def prepare(config: dict | str | Path, *, out: str | None = None, seeds: int | None = None,
            jobs: int | None = None, backend: str | None = None, scheduler: str | None = None) -> dict:
    """Load (if a path), apply CLI overrides, resolve. Raises UserError/ConfigError."""
    raw = load_yaml(config) if isinstance(config, (str, Path)) else dict(config)
    for key, val in (("out", out), ("seeds", seeds), ("jobs", jobs), ("backend", backend),
                     ("scheduler", scheduler)):
        if val is not None:
            raw[key] = val
    return resolve_config(raw)


def run_experiment(config: dict | str | Path, *, out: str | None = None, seeds: int | None = None,
                   variants: list[str] | None = None, jobs: int | None = None, force: bool = False,
                   backend: str | None = None, scheduler: str | None = None,
                   progress: Callable[[int, int, str], None] | None = None) -> BatchReport:
    """Run every (algorithm, variant, seed) of ``config`` not already finished.

    ``config`` is a path to a YAML file or a raw mapping. ``progress(done, total, label)`` is
    called after each finished run. Returns the batch report with the current runs.csv frame.
    """
    cfg = prepare(config, out=out, seeds=seeds, jobs=jobs, backend=backend, scheduler=scheduler)
    t0 = time.perf_counter()
    exp_dir = Path(cfg["out"]) / cfg["experiment"]
    specs = expand(cfg, variants=variants)
    done_ids = {p.stem for p in (exp_dir / "runs").glob("*.json")} if not force else set()
    todo = [s for s in specs if s.run_id not in done_ids]
    provenance = {"motorde_version": motorde.__version__, "git_commit": git_commit(),
                  "config_hash": config_hash(cfg)}
    exp_dir.mkdir(parents=True, exist_ok=True)
    if progress:
        progress(0, len(todo), todo[0].variant["name"] if todo else "")
    if todo:
        from motorde.experiments.parallel import map_runs
        for i, row in enumerate(map_runs(execute_run, cfg, todo, str(exp_dir), provenance)):
            if progress:
                nxt = todo[min(i + 1, len(todo) - 1)].variant["name"]
                progress(i + 1, len(todo), f"{row['algorithm']} {row['variant']} seed {row['seed']} -> {nxt}")
    frame = write_runs_csv(cfg, exp_dir)
    return BatchReport(cfg["experiment"], exp_dir, len(specs), len(specs) - len(todo), len(todo), frame,
                       time.perf_counter() - t0)
