"""Expand a config into runs, execute them over joblib and collect results into the store.

Finished runs (see :mod:`motorde.runner.store` for the folder layout and run keys) are
skipped unless ``force``. With a ``sweep:`` block every grid point is its own experiment folder
``<out>/<experiment>__<key>=<value>...`` (see docs/reliability.md).
"""
from __future__ import annotations

import contextlib
import functools
import io
import os
import signal
import subprocess
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Iterator

import numpy as np
from threadpoolctl import threadpool_limits

import motorde
from motorde.core import plugins
from motorde.core.errors import ConfigError, UserError, did_you_mean
from motorde.core.machine import row_fingerprint
from motorde.runner.config import SweepPoint, config_hash, resolve_points, used_plugins
from motorde.runner.overrides import blame_set, compose, parse_set
from motorde.families import get_family
from motorde.runner.store import (COMMON_COLUMNS, Claims, RunSpec, check_output_folder, label_columns, remove_stale_files,
                                   run_key, run_problem, store_run)
from motorde.runner.runs_table import import_rebuild_modules, rebuild_runs_csv

if TYPE_CHECKING:  # imported when the batch builds its frame: worker processes never need pandas
    import pandas as pd


def expand(cfg: dict, n_seeds: int | None = None, variants: list[str] | None = None) -> list[RunSpec]:
    """All runs of ``cfg``: algorithm x variant x seed, deterministic algorithms once."""
    fam = get_family(cfg["family"])
    n = cfg["seeds"] if n_seeds is None else n_seeds
    if variants:
        # a variant name, or an algorithm name for all its variants (pso, nsga2 and the oracle have
        # one variant named after them); what is not named does not run, the oracle included
        known = {v["name"] for a in cfg["algorithms"] for v in a["variants"]} | {a["name"] for a in cfg["algorithms"]}
        unknown = [v for v in variants if v not in known]
        if unknown:
            raise UserError(f"--variant: {unknown[0]!r} is not in this config{did_you_mean(unknown[0], known)}; "
                            f"allowed: {', '.join(sorted(known))}")
    specs = []
    for alg in cfg["algorithms"]:
        for var in alg["variants"]:
            if variants and var["name"] not in variants and alg["name"] not in variants:
                continue
            seeds = [0] if fam.deterministic(cfg, alg["name"]) else range(n)
            for s in seeds:
                specs.append(RunSpec(cfg["experiment"], cfg["family"], alg, var, int(s),
                                     run_key(cfg, alg, var, s)))
    return specs


def git_commit(where: Path | None = None) -> str:
    """HEAD of the checkout motorde runs from (12 hex digits), ``+dirty`` when a tracked file
    outside ``results/`` differs from it, "unknown" outside git. Changes under ``results/`` are
    data the runs themselves write (runs.csv, the reading study's tables): counting them made
    every experiment after the first of a ``make reproduce`` into ``results/`` "+dirty"."""
    here = Path(where) if where is not None else Path(__file__).resolve().parent
    try:
        out = subprocess.run(["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5)
        if out.returncode == 0:
            dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no", "--",
                                    ":(top,exclude)results"], cwd=here, capture_output=True, text=True,
                                   timeout=5).stdout.strip()
            return out.stdout.strip()[:12] + ("+dirty" if dirty else "")
    except (OSError, subprocess.SubprocessError):
        pass
    return "unknown"


_WATCHED_PARENT: list[int] = []
WATCHDOG_SECONDS = 0.5


def _watch_parent(parent: int) -> None:
    """In a loky worker: exit as soon as the batch process that started it is gone.

    A SIGKILLed ``motorde run`` cannot stop its workers, and loky's own shutdown needs a living
    parent; without this they would compute (and hold memory and cores) until their task ends.
    The worker is then re-parented, so its parent pid changes.
    """
    if _WATCHED_PARENT:
        return
    _WATCHED_PARENT.append(parent)

    def watch() -> None:
        while os.getppid() == parent:
            time.sleep(WATCHDOG_SECONDS)
        os._exit(70)

    threading.Thread(target=watch, name="motorde-parent-watchdog", daemon=True).start()


@functools.cache
def _one_blas_thread() -> None:
    """Pin BLAS/OpenMP to one thread in this process, once, for good.

    A threaded BLAS sums in an order that depends on its thread count, so SLSQP's iterates (CVT
    goal attainment) would depend on --jobs: loky gives each worker fewer threads than the main
    process has. Runs are small and the parallelism is across runs. The limit is not undone after
    a run: with the threading backend, runs overlap and one run's exit would lift it for another.
    """
    threadpool_limits(limits=1)


def compute_run(cfg: dict, spec: RunSpec, provenance: dict, labels: dict | None = None,
                tag: int = 0, parent: int | None = None) -> tuple[int, dict, bytes]:
    """Worker entry point: run one spec; return (tag, result row, npz bytes). Writes nothing.

    ``parent``: pid of the batch process when this runs in a local worker process (loky); the
    worker then exits when that process dies (:func:`_watch_parent`)."""
    if parent is not None and parent != os.getpid():
        _watch_parent(parent)
    # a worker process starts without the plugins the batch process imported: the resolved
    # config names them (plugins: and --plugin), installed ones come by entry point
    plugins.load(cfg.get("plugins", []))
    fam = get_family(spec.family)
    _one_blas_thread()
    row, arrays = fam.execute(cfg, spec.algorithm, spec.variant, spec.seed)
    # the fingerprint of the process that computed the run (a Dask worker may be another machine)
    used = used_plugins(cfg, spec.algorithm, spec.variant)
    # the versions this process imported (a Dask worker's own install); only when plugins are used
    prov = {**provenance, "plugins": ";".join(f"{n}={v}" for n, v in used.items())} if used else provenance
    full = {"experiment": spec.experiment, "algorithm": spec.algorithm["name"], "variant": spec.variant["name"],
            "seed": spec.seed, **label_columns(labels or {}), **row, **prov, **row_fingerprint(),
            "run_key": spec.key}
    return tag, full, npz_bytes(arrays)


def npz_bytes(arrays: dict) -> bytes:
    """A run's arrays as .npz bytes, uncompressed (``np.savez``): the trajectories are floats that
    deflate shrinks by ~20 % at ~9x the cost of writing them (7 ms a DC run, 4 % of its time);
    ``np.load`` reads either."""
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def execute_run(cfg: dict, spec: RunSpec, exp_dir: str, provenance: dict) -> dict:
    """Compute and store one run (no claim): kept for scripts that drive single runs."""
    _, row, npz = compute_run(cfg, spec, provenance)
    store_run(Path(exp_dir), spec, row, npz)
    return row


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
    warnings: list = field(default_factory=list)  # damaged runs found (and recomputed), runs.csv kept aside
    other_rows: int = 0                  # rows of other configs kept in the runs.csv files
    signal: int = signal.SIGINT          # what interrupted the batch (when ``interrupted``)


class BatchInterrupted(KeyboardInterrupt):
    """The batch was interrupted (SIGINT or SIGTERM); finished runs are stored and runs.csv rebuilt.
    ``exit_code`` is the shell's convention, 128 + the signal number (130, 143)."""

    def __init__(self, report: BatchReport):
        super().__init__("interrupted")
        self.report = report

    @property
    def exit_code(self) -> int:
        return 128 + int(self.report.signal)


class _Interrupts:
    """SIGINT and SIGTERM during a batch, handled in Python and never inside a run's compiled code.

    When the runs execute in this process (``--jobs 1``, backend sequential) a signal that arrives
    while a run is being computed is only noted: the run finishes and is stored, and the batch
    stops before the next one (:meth:`check`). Raising there instead would land inside a numba
    kernel, which turns the KeyboardInterrupt into a SystemError and skips the cleanup. A signal
    between runs (or while waiting for parallel workers, whose kernels run elsewhere) stops the
    batch at once. A second signal during a run stops it at once too.
    """

    def __init__(self) -> None:
        self.signum: int | None = None
        self.count = 0
        self.in_run = False

    def handler(self, signum, frame) -> None:
        self.count += 1
        if self.signum is None:
            self.signum = signum
        if not self.in_run or self.count > 1:
            raise KeyboardInterrupt

    def check(self) -> None:
        """Raise KeyboardInterrupt when a signal was noted (called between runs)."""
        if self.signum is not None:
            raise KeyboardInterrupt

    def call(self, fn: Callable, *args):
        """``fn(*args)`` with signals deferred to its end (one run, in this process)."""
        self.in_run = True
        try:
            return fn(*args)
        finally:
            self.in_run = False

    @contextlib.contextmanager
    def installed(self) -> Iterator["_Interrupts"]:
        """Handle SIGINT and SIGTERM for the batch (only the main thread may; elsewhere the
        caller's handlers stay)."""
        if threading.current_thread() is not threading.main_thread():
            yield self
            return
        previous = {}
        for sig in (signal.SIGINT, signal.SIGTERM):
            with contextlib.suppress(ValueError, OSError):
                current = signal.getsignal(sig)
                if sig == signal.SIGINT and current in (signal.SIG_IGN, None):
                    continue  # started with Ctrl-C ignored (a background job): leave it so
                previous[sig] = current
                signal.signal(sig, self.handler)
        try:
            yield self
        finally:
            for sig, old in previous.items():
                signal.signal(sig, old)


def _in_run(interrupts: "_Interrupts"):
    """The worker entry point for runs computed in this process, signals deferred to its end."""
    def call(*args):
        return interrupts.call(compute_run, *args)
    return call


def prepare(config: dict | str | Path, *, out: str | None = None, seeds: int | None = None,
            jobs: int | None = None, backend: str | None = None, scheduler: str | None = None,
            readings: list[str] | None = None, sets: list[str] | None = None) -> dict:
    """Load (if a path), apply CLI overrides, resolve. Raises UserError/ConfigError."""
    return prepare_points(config, out=out, seeds=seeds, jobs=jobs, backend=backend, scheduler=scheduler,
                          readings=readings, sets=sets)[0]


def prepare_points(config: dict | str | Path, *, out: str | None = None, seeds: int | None = None,
                   jobs: int | None = None, backend: str | None = None, scheduler: str | None = None,
                   readings: list[str] | None = None,
                   sets: list[str] | None = None) -> tuple[dict, list[SweepPoint]]:
    """Like :func:`prepare`, also returning the sweep points (one point without a sweep).

    ``readings`` and ``sets`` compose the raw config first (runner/overrides.py), so the
    overridden values are part of the resolved config every run key hashes."""
    raw, set_keys = compose(config, readings, sets)
    for key, val in (("out", out), ("seeds", seeds), ("jobs", jobs), ("backend", backend),
                     ("scheduler", scheduler)):
        if val is not None:
            raw[key] = val
    try:
        cfg, points = resolve_points(raw)
    except ConfigError as exc:
        raise blame_set(exc, set_keys) from None
    _refuse_swept_sets(points, list(sets or []), raw.get("sweep") or {})
    return cfg, points


def _refuse_swept_sets(points: list[SweepPoint], sets: list[str], sweep: dict) -> None:
    """A ``--set`` of a key the config sweeps would be overwritten at every grid point without a
    word, so the run would not be what the command line says: it is an error instead."""
    swept = list(points[0].labels) if points and points[0].labels else []
    names = dict(zip(swept, sweep))  # canonical key -> the key as written under sweep:
    for item in sets:
        key, value = parse_set(item)
        for ck in swept:
            hit = (key == ck or key.startswith(ck + ".") or ck.startswith(key + ".")
                   or (ck in ("F", "K") and key.split(".")[-1] == ck))
            if hit:
                raise ConfigError(f"--set {key}", value, f"a key this config does not sweep (sweep.{names.get(ck, ck)} "
                                  "sets it at every point: change the sweep's values instead)")


def plan(config: dict | str | Path, variants: list[str] | None = None, **overrides) -> list[tuple[SweepPoint, list[RunSpec]]]:
    """Every point of ``config`` with its runs (what `motorde validate` counts)."""
    _, points = prepare_points(config, **overrides)
    return [(p, expand(p.cfg, variants=variants)) for p in points]


CSV_REFRESH_SECONDS = 1.0
# ... and at least this many times the last rebuild's own time apart: a rebuild reads the folder
# and writes runs.csv and runs.parquet, which grows with the folder, so the rebuilds of a long
# batch cost at most ~1 / CSV_REFRESH_COST_FACTOR of its time
CSV_REFRESH_COST_FACTOR = 50.0


def run_status(exp_dir: Path, spec: RunSpec, force: bool = False) -> str:
    """'finished', 'todo', 'forced' or 'damaged: <what>' for one planned run (reads, never writes)."""
    problem = run_problem(exp_dir, spec)
    if force:
        return "forced"
    if problem is None:
        return "finished"
    return "todo" if problem == "absent" else f"damaged: {problem}"


def dry_run(config: dict | str | Path, *, variants: list[str] | None = None, force: bool = False,
            **overrides) -> list[tuple[Path, RunSpec, str]]:
    """What `motorde run` would do: (experiment folder, run, :func:`run_status`) for every run.
    Validates like a real run and writes nothing."""
    _, points = prepare_points(config, **overrides)
    return [(Path(p.cfg["out"]) / p.name, spec, run_status(Path(p.cfg["out"]) / p.name, spec, force))
            for p in points for spec in expand(p.cfg, variants=variants)]


def _storage_error(exc: OSError, executed: int) -> UserError:
    """One line for a write that failed mid-batch (full disk, folder removed, ...)."""
    what = exc.strerror or type(exc).__name__
    where = f" {exc.filename}" if exc.filename else ""
    return UserError(f"cannot write{where} ({what}); {executed} run(s) of this batch were stored and are kept; "
                     "fix the output folder (free space, permissions) and run the same command again to resume")


def run_experiment(config: dict | str | Path, *, out: str | None = None, seeds: int | None = None,
                   variants: list[str] | None = None, jobs: int | None = None, force: bool = False,
                   backend: str | None = None, scheduler: str | None = None,
                   progress: Callable[[int, int, str], None] | None = None,
                   readings: list[str] | None = None, sets: list[str] | None = None) -> BatchReport:
    """Run every (sweep point, algorithm, variant, seed) of ``config`` not already finished.

    ``config`` is a path to a YAML file or a raw mapping. ``progress(done, total, label)`` is
    called after each finished run. Returns the batch report with the current runs.csv frame
    (all points' rows for a sweep). Validation, the variant filter and the backend check all
    happen before anything is written. On SIGINT or SIGTERM the finished runs are kept (with
    ``--jobs 1`` the run in flight is finished first, see :class:`_Interrupts`), every runs.csv is
    rebuilt and :class:`BatchInterrupted` is raised.
    """
    base, points = prepare_points(config, out=out, seeds=seeds, jobs=jobs, backend=backend, scheduler=scheduler,
                                  readings=readings, sets=sets)
    return run_points(base, points, variants=variants, force=force, progress=progress)


def run_points(base: dict, points: list[SweepPoint], *, variants: list[str] | None = None, force: bool = False,
               progress: Callable[[int, int, str], None] | None = None) -> BatchReport:
    """Run the given resolved points as one batch (what :func:`run_experiment` does after
    resolving a config). Each point runs into ``<point.cfg['out']>/<point.name>``; ``base``
    gives the execution keys (jobs, backend, scheduler) and the report's name. Points may come
    from different configs and families (the reading study runs Exp 1-4 of many readings in
    one batch, so the workers never wait for a slow experiment to finish)."""
    from motorde.runner.parallel import backend_session, check_backend, map_tasks

    t0 = time.perf_counter()
    plans = [(p, Path(p.cfg["out"]) / p.name, expand(p.cfg, variants=variants)) for p in points]
    check_backend(base)
    provenance = {"motorde_version": motorde.__version__, "git_commit": git_commit()}
    todo: list[tuple[int, RunSpec]] = []
    warnings: list[str] = []
    total = 0
    for i, (p, exp_dir, specs) in enumerate(plans):
        total += len(specs)
        for s in specs:
            status = run_status(exp_dir, s, force)
            if status.startswith("damaged"):
                warnings.append(f"damaged run {exp_dir / 'runs' / s.run_id}: {status[len('damaged: '):]}; recomputed")
            if status != "finished":
                todo.append((i, s))
    claims = Claims(force)
    state = {"executed": 0, "elsewhere": 0, "done": 0, "last_csv": time.monotonic(), "csv_cost": 0.0}
    dirty: set[int] = set()
    deferred: list[tuple[int, RunSpec]] = []
    prov = [{**provenance, "config_hash": config_hash(p.cfg)} for p, _, _ in plans]

    def tick(label: str) -> None:
        state["done"] += 1
        if progress:
            progress(state["done"], len(todo), label)

    def tasks(items: list[tuple[int, RunSpec]], block: bool) -> Iterator[tuple]:
        for i, spec in items:
            signals.check()  # between runs: nothing is claimed or computed after a signal
            p, exp_dir, _ = plans[i]
            status = claims.acquire(exp_dir, spec, block)
            if status == "busy":
                deferred.append((i, spec))
            elif status == "done":
                state["elsewhere"] += 1
                tick(f"{spec.algorithm['name']} {spec.variant['name']} seed {spec.seed} (finished elsewhere)")
            else:
                claimed.append((i, spec))
                yield p.cfg, spec, prov[i], p.labels, len(claimed) - 1, watch

    rebuilt_notes: dict[str, None] = {}  # warnings of the rebuilds (a runs.csv kept aside), once each

    def rebuild(i: int):
        p, exp_dir, _ = plans[i]
        res = rebuild_runs_csv(p.cfg, exp_dir, p.labels)
        rebuilt_notes.update(dict.fromkeys(res.warnings(exp_dir)))
        return res

    def refresh(force_all: bool = False) -> None:
        t = time.monotonic()
        which = range(len(plans)) if force_all else sorted(dirty)
        for i in which:
            rebuild(i)
        dirty.clear()
        state["last_csv"] = time.monotonic()
        state["csv_cost"] = state["last_csv"] - t

    from motorde.runner.parallel import runs_in_process

    claimed: list[tuple[int, RunSpec]] = []
    watch = os.getpid() if base["backend"] == "loky" and base["jobs"] != 1 else None
    failure: Exception | None = None
    if progress:
        progress(0, len(todo), "")
    interrupted = False
    signals = _Interrupts()
    worker = _in_run(signals) if runs_in_process(base) else compute_run
    import_rebuild_modules()  # before the handlers: never a first import cut by a signal
    try:
        with signals.installed(), backend_session(base):
            for exp_dir in dict.fromkeys(e for _, e, _ in plans):
                check_output_folder(exp_dir)  # before anything is computed: a bad folder costs nothing
                remove_stale_files(exp_dir)
            for passno in (0, 1):
                items = todo if passno == 0 else list(deferred)
                if passno == 1:
                    deferred.clear()  # runs another process held: wait for it, then skip or compute
                if not items:
                    continue
                for tag, row, npz in map_tasks(worker, tasks(items, block=passno == 1), base):
                    i, spec = claimed[tag]
                    store_run(plans[i][1], spec, row, npz)
                    claims.release(plans[i][1], spec, finished=True)
                    state["executed"] += 1
                    dirty.add(i)
                    tick(f"{row['algorithm']} {row['variant']} seed {row['seed']}")
                    signals.check()  # a signal noted during the run stops the batch here, the run stored
                    if time.monotonic() - state["last_csv"] >= max(CSV_REFRESH_SECONDS,
                                                                   CSV_REFRESH_COST_FACTOR * state["csv_cost"]):
                        refresh()
    except KeyboardInterrupt:
        interrupted = True
    except SystemError:
        # a second Ctrl-C raised inside a compiled kernel comes out as a SystemError
        if signals.signum is None:
            raise
        interrupted = True
    except OSError as exc:  # a write failed (full disk, ...): keep what is stored, say so in one line
        failure = exc
    finally:
        claims.release_all()
    frames, point_rows = [], []
    other_rows = 0
    for i, (p, exp_dir, _) in enumerate(plans):
        if not exp_dir.exists() and interrupted:
            continue
        try:
            res = rebuild(i)
        except (OSError, UserError) as exc:
            failure = failure or exc
            continue
        frames.append(res.frame)
        other_rows += res.other_rows
        point_rows.append((p.name, p.labels, exp_dir, len(res.frame)))
    if failure is not None and not interrupted:
        if isinstance(failure, UserError):
            raise failure
        raise _storage_error(failure, state["executed"])
    import pandas as pd

    if len(plans) == 1:
        frame, out_dir = (frames[0] if frames else pd.DataFrame(columns=COMMON_COLUMNS)), plans[0][1]
    else:
        frames = [f for f in frames if len(f)]
        frame = pd.concat(frames, ignore_index=True) if frames else pd.DataFrame(columns=COMMON_COLUMNS)
        out_dir = Path(base["out"])
    report = BatchReport(base["experiment"], out_dir, total, total - len(todo) + state["elsewhere"],
                         state["executed"], frame, time.perf_counter() - t0,
                         finished_elsewhere=state["elsewhere"], points=point_rows, interrupted=interrupted,
                         warnings=warnings + list(rebuilt_notes), other_rows=other_rows,
                         signal=signals.signum or signal.SIGINT)
    if interrupted:
        raise BatchInterrupted(report)
    return report
