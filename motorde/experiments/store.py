"""The on-disk store of one experiment folder: run keys, atomic writes, per-run claims, runs.csv.

Layout of ``<out>/<experiment>/``:
  runs/<run_id>.json   one tidy result row per run (written atomically)
  runs/<run_id>.npz    that run's arrays (trajectories, per-window diagnostics, front)
  runs/<run_id>.lock   held (flock) by the process computing that run; removed when it is stored
  runs.csv             every finished run of the current config, rebuilt (atomically, under
                       .lock) at most every ``runner.CSV_REFRESH_SECONDS`` during a batch and at its end
  resolved_config.yaml the config with every default filled in

A run is identified by a hash of everything that can change its result (the resolved family
settings, the algorithm entry, the variant, the seed index, the base seed); ``--out``,
``--jobs``, ``--backend`` and ``--scheduler`` are not part of it. The batch that fills the
store is :mod:`motorde.experiments.runner`.
"""
from __future__ import annotations

import contextlib
import fcntl
import json
import os
import tempfile
import threading
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np
import pandas as pd
import yaml

from motorde.experiments.config import EXECUTION_KEYS, RESULTS_VERSION, hashed_settings, stable_hash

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
    settings = {k: v for k, v in hashed_settings(cfg).items()
                if k not in EXECUTION_KEYS + ("algorithms", "experiment", "sweep")}
    alg = {"name": algorithm["name"], "params": algorithm.get("params", {})}
    return stable_hash({"v": RESULTS_VERSION, "settings": settings, "algorithm": alg, "variant": variant,
                        "seed": int(seed)})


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


def store_run(exp_dir: Path, spec: RunSpec, row: dict, npz: bytes) -> None:
    """Write a run's npz then its json, each atomically; the json marks the run finished."""
    runs = Path(exp_dir) / "runs"
    atomic_write_bytes(runs / f"{spec.run_id}.npz", npz)
    atomic_write_bytes(runs / f"{spec.run_id}.json", json.dumps(row, default=_json_default, allow_nan=True).encode())


def label_columns(labels: dict) -> dict:
    """Swept keys as runs.csv columns (dotted names; list values as JSON text)."""
    return {k: (json.dumps(v) if isinstance(v, (list, tuple, dict)) else v) for k, v in labels.items()}


class Claims:
    """Per-run claims between processes sharing a results folder.

    A run is computed only by the process holding an exclusive ``flock`` on
    ``runs/<run_id>.lock``. The kernel drops the lock when its holder dies (even by SIGKILL), so
    a claim never goes stale. After taking the lock the run's json is checked again: a run
    finished meanwhile by another process is not recomputed (unless ``force``).
    """

    def __init__(self, force: bool):
        self.force = force
        self._held: dict[str, int] = {}
        self._mutex = threading.Lock()

    @staticmethod
    def _lock_path(exp_dir: Path, spec: RunSpec) -> Path:
        return Path(exp_dir) / "runs" / f"{spec.run_id}.lock"

    def acquire(self, exp_dir: Path, spec: RunSpec, block: bool) -> str:
        """'claimed', 'done' (finished by someone else) or 'busy' (another process holds it)."""
        path = self._lock_path(exp_dir, spec)
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | (0 if block else fcntl.LOCK_NB))
        except BlockingIOError:
            os.close(fd)
            return "busy"
        if not self.force and path.with_suffix(".json").exists():
            with contextlib.suppress(OSError):
                os.unlink(path)  # our open() may have re-created it; finished runs keep no lock file
            fcntl.flock(fd, fcntl.LOCK_UN)
            os.close(fd)
            return "done"
        with self._mutex:
            self._held[str(path)] = fd
        return "claimed"

    def release(self, exp_dir: Path, spec: RunSpec, finished: bool) -> None:
        path = self._lock_path(exp_dir, spec)
        with self._mutex:
            fd = self._held.pop(str(path), None)
        if fd is None:
            return
        if finished:  # safe: whoever next locks this path re-checks the json first
            with contextlib.suppress(OSError):
                os.unlink(path)
        fcntl.flock(fd, fcntl.LOCK_UN)
        os.close(fd)

    def release_all(self) -> None:
        with self._mutex:
            held, self._held = self._held, {}
        for fd in held.values():
            with contextlib.suppress(OSError):
                fcntl.flock(fd, fcntl.LOCK_UN)
                os.close(fd)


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


def _belongs(cfg: dict, row) -> bool:
    """Whether ``row`` is a finished run of ``cfg``: its run_key is the one this config gives
    its (algorithm, variant, seed)."""
    if not isinstance(row, dict):
        return False
    alg = next((a for a in cfg["algorithms"] if a["name"] == row.get("algorithm")), None)
    if alg is None:
        return False
    var = next((v for v in alg["variants"] if v["name"] == row.get("variant")), None)
    try:
        seed = int(row.get("seed", -1))
    except (TypeError, ValueError):
        return False
    return var is not None and row.get("run_key") == run_key(cfg, alg, var, seed)


# floats must come back bit for bit, so that a kept row is written back unchanged: pandas 3
# parses exactly by default (and deprecates the option), pandas 2 needs round_trip
_EXACT_FLOATS = {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}


def _rows_without_run_files(cfg: dict, exp_dir: Path, have: set[str]) -> list[dict]:
    """Rows of the existing runs.csv that belong to ``cfg`` but whose per-run files are absent
    (a committed results folder, or a deleted ``runs/``). Rebuilding runs.csv keeps them, so a
    partial batch never drops finished runs; a run computed again replaces its row."""
    path = exp_dir / "runs.csv"
    if not path.exists():
        return []
    try:
        old = pd.read_csv(path, **_EXACT_FLOATS)
    except (OSError, ValueError, UnicodeDecodeError, pd.errors.ParserError):
        return []
    if "run_key" not in old:
        return []
    return [r for r in old.to_dict("records") if r["run_key"] not in have and _belongs(cfg, r)]


def collect(cfg: dict, exp_dir: Path, labels: dict | None = None) -> pd.DataFrame:
    """Rows of every finished run whose key matches the current config (swept keys as columns):
    the per-run files, plus the rows of runs.csv that have none (``_rows_without_run_files``)."""
    rows = []
    for path in sorted((exp_dir / "runs").glob("*.json")):
        try:
            row = json.loads(path.read_text())
        except (OSError, json.JSONDecodeError, UnicodeDecodeError):
            continue
        if _belongs(cfg, row):
            rows.append(row)
    rows += _rows_without_run_files(cfg, exp_dir, {r["run_key"] for r in rows})
    label_cols = list(label_columns(labels or {}))
    if not rows:
        return pd.DataFrame(columns=COMMON_COLUMNS + label_cols)
    df = pd.DataFrame(rows)
    for k, v in label_columns(labels or {}).items():
        df[k] = v
    df["experiment"] = cfg["experiment"]
    alg_order = {a["name"]: i for i, a in enumerate(cfg["algorithms"])}
    var_order = {v["name"]: j for a in cfg["algorithms"] for j, v in enumerate(a["variants"])}
    df = df.assign(_a=df["algorithm"].map(alg_order), _v=df["variant"].map(var_order))
    df = df.sort_values(["_a", "_v", "seed"]).drop(columns=["_a", "_v"]).reset_index(drop=True)
    head = COMMON_COLUMNS + label_cols
    first = head + [c for c in df.columns if c not in head + PROVENANCE_COLUMNS + TIMING_COLUMNS]
    return df[first + [c for c in TIMING_COLUMNS + PROVENANCE_COLUMNS if c in df.columns]]


def write_runs_csv(cfg: dict, exp_dir: Path, labels: dict | None = None) -> pd.DataFrame:
    """Rebuild runs.csv (and resolved_config.yaml) from the per-run files, under the folder lock."""
    with locked(exp_dir):
        df = collect(cfg, exp_dir, labels)
        atomic_write_bytes(exp_dir / "runs.csv", df.to_csv(index=False).encode())
        resolved = {k: v for k, v in cfg.items() if k not in ("out",)}
        if labels:
            resolved["sweep_point"] = dict(labels)
        atomic_write_bytes(exp_dir / "resolved_config.yaml",
                           yaml.safe_dump(resolved, sort_keys=False).encode())
    return df

