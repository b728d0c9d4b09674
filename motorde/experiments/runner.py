"""Expand a config into runs, execute them over joblib, cache and collect results.

Layout of ``<out>/<experiment>/``:
  runs/<run_id>.json   one tidy result row per run (written atomically)
  runs/<run_id>.npz    that run's arrays (trajectories, per-window diagnostics, front)
  runs/<run_id>.lock   held (flock) by the process computing that run; removed when it is stored
  runs.csv             every finished run of the current config, rebuilt (atomically, under
                       .lock) at most every CSV_REFRESH_SECONDS during a batch and at its end
  resolved_config.yaml the config with every default filled in

A run is identified by a hash of everything that can change its result (the resolved family
settings, the algorithm entry, the variant, the seed index, the base seed); ``--out``,
``--jobs``, ``--backend`` and ``--scheduler`` are not part of it. Finished runs are skipped
unless ``force``. With a ``sweep:`` block every grid point is its own experiment folder
``<out>/<experiment>__<key>=<value>...`` (see docs/reliability.md).
"""
from __future__ import annotations

import contextlib
import fcntl
import io
import json
import os
import subprocess
import tempfile
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterator

import numpy as np
import pandas as pd
import yaml

import motorde
from motorde.core.errors import UserError
from motorde.experiments.config import (EXECUTION_KEYS, RESULTS_VERSION, SweepPoint, config_hash, load_yaml,
                                        resolve_points, stable_hash)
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


def compute_run(cfg: dict, spec: RunSpec, provenance: dict, labels: dict | None = None,
                tag: int = 0) -> tuple[int, dict, bytes]:
    """Worker entry point: run one spec; return (tag, result row, npz bytes). Writes nothing."""
    fam = get_family(spec.family)
    row, arrays = fam.execute(cfg, spec.algorithm, spec.variant, spec.seed)
    full = {"experiment": spec.experiment, "algorithm": spec.algorithm["name"], "variant": spec.variant["name"],
            "seed": spec.seed, **label_columns(labels or {}), **row, **provenance, "run_key": spec.key}
    buf = io.BytesIO()
    np.savez_compressed(buf, **arrays)
    return tag, full, buf.getvalue()


def store_run(exp_dir: Path, spec: RunSpec, row: dict, npz: bytes) -> None:
    """Write a run's npz then its json, each atomically; the json marks the run finished."""
    runs = Path(exp_dir) / "runs"
    atomic_write_bytes(runs / f"{spec.run_id}.npz", npz)
    atomic_write_bytes(runs / f"{spec.run_id}.json", json.dumps(row, default=_json_default, allow_nan=True).encode())


def execute_run(cfg: dict, spec: RunSpec, exp_dir: str, provenance: dict) -> dict:
    """Compute and store one run (no claim): kept for scripts that drive single runs."""
    _, row, npz = compute_run(cfg, spec, provenance)
    store_run(Path(exp_dir), spec, row, npz)
    return row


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
    finished_elsewhere: int = 0          # runs another process finished while this batch ran
    points: list = field(default_factory=list)  # per sweep point: (name, labels, out_dir, rows)
    interrupted: bool = False


class BatchInterrupted(KeyboardInterrupt):
    """The batch was interrupted (SIGINT); finished runs are stored and runs.csv rebuilt."""

    def __init__(self, report: BatchReport):
        super().__init__("interrupted")
        self.report = report


def prepare(config: dict | str | Path, *, out: str | None = None, seeds: int | None = None,
            jobs: int | None = None, backend: str | None = None, scheduler: str | None = None) -> dict:
    """Load (if a path), apply CLI overrides, resolve. Raises UserError/ConfigError."""
    return prepare_points(config, out=out, seeds=seeds, jobs=jobs, backend=backend, scheduler=scheduler)[0]


def prepare_points(config: dict | str | Path, *, out: str | None = None, seeds: int | None = None,
                   jobs: int | None = None, backend: str | None = None,
                   scheduler: str | None = None) -> tuple[dict, list[SweepPoint]]:
    """Like :func:`prepare`, also returning the sweep points (one point without a sweep)."""
    raw = load_yaml(config) if isinstance(config, (str, Path)) else dict(config)
    for key, val in (("out", out), ("seeds", seeds), ("jobs", jobs), ("backend", backend),
                     ("scheduler", scheduler)):
        if val is not None:
            raw[key] = val
    return resolve_points(raw)


def plan(config: dict | str | Path, variants: list[str] | None = None, **overrides) -> list[tuple[SweepPoint, list[RunSpec]]]:
    """Every point of ``config`` with its runs (what `motorde validate` counts)."""
    _, points = prepare_points(config, **overrides)
    return [(p, expand(p.cfg, variants=variants)) for p in points]


CSV_REFRESH_SECONDS = 1.0


def run_experiment(config: dict | str | Path, *, out: str | None = None, seeds: int | None = None,
                   variants: list[str] | None = None, jobs: int | None = None, force: bool = False,
                   backend: str | None = None, scheduler: str | None = None,
                   progress: Callable[[int, int, str], None] | None = None) -> BatchReport:
    """Run every (sweep point, algorithm, variant, seed) of ``config`` not already finished.

    ``config`` is a path to a YAML file or a raw mapping. ``progress(done, total, label)`` is
    called after each finished run. Returns the batch report with the current runs.csv frame
    (all points' rows for a sweep). Validation, the variant filter and the backend check all
    happen before anything is written. On SIGINT the finished runs are kept, every runs.csv is
    rebuilt and :class:`BatchInterrupted` is raised.
    """
    base, points = prepare_points(config, out=out, seeds=seeds, jobs=jobs, backend=backend, scheduler=scheduler)
    return run_points(base, points, variants=variants, force=force, progress=progress)


def run_points(base: dict, points: list[SweepPoint], *, variants: list[str] | None = None, force: bool = False,
               progress: Callable[[int, int, str], None] | None = None) -> BatchReport:
    """Run the given resolved points as one batch (what :func:`run_experiment` does after
    resolving a config). Each point runs into ``<point.cfg['out']>/<point.name>``; ``base``
    gives the execution keys (jobs, backend, scheduler) and the report's name. Points may come
    from different configs and families (the reading study runs Exp 1-4 of many readings in
    one batch, so the workers never wait for a slow experiment to finish)."""
    from motorde.experiments.parallel import backend_session, check_backend, map_tasks

    t0 = time.perf_counter()
    plans = [(p, Path(p.cfg["out"]) / p.name, expand(p.cfg, variants=variants)) for p in points]
    check_backend(base)
    provenance = {"motorde_version": motorde.__version__, "git_commit": git_commit()}
    todo: list[tuple[int, RunSpec]] = []
    total = 0
    for i, (p, exp_dir, specs) in enumerate(plans):
        total += len(specs)
        done_ids = set() if force else {q.stem for q in (exp_dir / "runs").glob("*.json")}
        todo += [(i, s) for s in specs if s.run_id not in done_ids]
    claims = Claims(force)
    state = {"executed": 0, "elsewhere": 0, "done": 0, "last_csv": time.monotonic()}
    dirty: set[int] = set()
    deferred: list[tuple[int, RunSpec]] = []
    prov = [{**provenance, "config_hash": config_hash(p.cfg)} for p, _, _ in plans]

    def tick(label: str) -> None:
        state["done"] += 1
        if progress:
            progress(state["done"], len(todo), label)

    def tasks(items: list[tuple[int, RunSpec]], block: bool) -> Iterator[tuple]:
        for i, spec in items:
            p, exp_dir, _ = plans[i]
            status = claims.acquire(exp_dir, spec, block)
            if status == "busy":
                deferred.append((i, spec))
            elif status == "done":
                state["elsewhere"] += 1
                tick(f"{spec.algorithm['name']} {spec.variant['name']} seed {spec.seed} (finished elsewhere)")
            else:
                claimed.append((i, spec))
                yield p.cfg, spec, prov[i], p.labels, len(claimed) - 1

    def refresh(force_all: bool = False) -> None:
        which = range(len(plans)) if force_all else sorted(dirty)
        for i in which:
            p, exp_dir, _ = plans[i]
            write_runs_csv(p.cfg, exp_dir, p.labels)
        dirty.clear()
        state["last_csv"] = time.monotonic()

    claimed: list[tuple[int, RunSpec]] = []
    if progress:
        progress(0, len(todo), "")
    interrupted = False
    try:
        with backend_session(base):
            for exp_dir in {str(e) for _, e, _ in plans}:
                Path(exp_dir).mkdir(parents=True, exist_ok=True)
            for passno in (0, 1):
                items = todo if passno == 0 else list(deferred)
                if passno == 1:
                    deferred.clear()  # runs another process held: wait for it, then skip or compute
                if not items:
                    continue
                for tag, row, npz in map_tasks(compute_run, tasks(items, block=passno == 1), base):
                    i, spec = claimed[tag]
                    store_run(plans[i][1], spec, row, npz)
                    claims.release(plans[i][1], spec, finished=True)
                    state["executed"] += 1
                    dirty.add(i)
                    tick(f"{row['algorithm']} {row['variant']} seed {row['seed']}")
                    if time.monotonic() - state["last_csv"] >= CSV_REFRESH_SECONDS:
                        refresh()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        claims.release_all()
    frames, point_rows = [], []
    for i, (p, exp_dir, _) in enumerate(plans):
        if not exp_dir.exists() and interrupted:
            continue
        df = write_runs_csv(p.cfg, exp_dir, p.labels)
        frames.append(df)
        point_rows.append((p.name, p.labels, exp_dir, len(df)))
    if len(plans) == 1:
        frame, out_dir = (frames[0] if frames else pd.DataFrame(columns=COMMON_COLUMNS)), plans[0][1]
    else:
        frames = [f for f in frames if len(f)]
        frame = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=COMMON_COLUMNS)
        out_dir = Path(base["out"])
    report = BatchReport(base["experiment"], out_dir, total, total - len(todo) + state["elsewhere"],
                         state["executed"], frame, time.perf_counter() - t0,
                         finished_elsewhere=state["elsewhere"], points=point_rows, interrupted=interrupted)
    if interrupted:
        raise BatchInterrupted(report)
    return report
