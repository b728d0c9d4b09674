"""The on-disk store of one experiment folder: run keys, atomic writes, per-run claims, runs.csv.

Layout of ``<out>/<experiment>/``:
  runs/<run_id>.json   one tidy result row per run (written atomically)
  runs/<run_id>.npz    that run's arrays (trajectories, per-window diagnostics, front)
  runs/<run_id>.lock   held (flock) by the process computing that run; removed when it is stored
  runs.csv             every stored run of the folder, rebuilt (atomically, under .lock) at most
                       every ``runner.CSV_REFRESH_SECONDS`` (and ``CSV_REFRESH_COST_FACTOR``
                       times a rebuild's own time) during a batch and at its end: the rows
                       of the current config first, then those of every other config that ran
                       here, grouped by their ``config_hash`` (a rebuild never drops a row that
                       exists nowhere else; see :func:`motorde.runner.runs_table.rebuild_runs_csv`)
  runs.parquet         the same rows, typed
  runs-unparsed-<time>.csv  a runs.csv that could not be read whole, kept as it was by the rebuild
  resolved_config.yaml the config with every default filled in

A run is identified by a hash of everything that can change its result (the resolved family
settings, the algorithm entry, the variant, the seed index, the base seed); ``--out``,
``--jobs``, ``--backend`` and ``--scheduler`` are not part of it. The batch that fills the
store is :mod:`motorde.runner.runner`.
"""
from __future__ import annotations

import contextlib
import fcntl
import json
import os
import stat
import tempfile
import threading
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Iterator

import numpy as np

from motorde.core.errors import UserError
from motorde.core.loading import file_problem, is_dir, is_regular_file, load_json_file
from motorde.core.machine import FINGERPRINT_COLUMNS
from motorde.runner.config import (EXECUTION_KEYS, RESULTS_VERSION, hashed_params, hashed_settings, stable_hash,
                                   used_plugins)
from motorde.families import get_family

if TYPE_CHECKING:  # pandas (and pyarrow, which it loads) is imported where a frame is made: a run
    pass  # and a worker process do not need it (~0.4 s of every process's start)

COMMON_COLUMNS = ["experiment", "algorithm", "variant", "seed"]
# the machine a run computed on (core.machine.FINGERPRINT_COLUMNS) sits among the provenance
# plugins: name=version;... of the plugins a run used (a column only when some run used one)
PROVENANCE_COLUMNS = ["motorde_version", "git_commit", "plugins", *FINGERPRINT_COLUMNS, "config_hash", "run_key"]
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
                if k not in EXECUTION_KEYS + ("algorithms", "experiment", "sweep", "plugins")}
    fam = get_family(cfg.get("family", "dc_motor"))
    alg = {"name": algorithm["name"], "params": hashed_params(fam, algorithm["name"], algorithm.get("params", {}))}
    key = {"v": RESULTS_VERSION, "settings": settings, "algorithm": alg, "variant": variant, "seed": int(seed)}
    used = used_plugins(cfg, algorithm, variant)
    if used:  # only then: runs of motorde's own families and algorithms keep their keys
        key["plugins"] = used
    return stable_hash(key)


def _current_umask() -> int:
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


# mkstemp creates 0600 files whatever the umask; results are shared, so they get the mode an
# ordinary open() would give (0666 minus the umask, read when the module loads)
FILE_MODE = 0o666 & ~_current_umask()
TMP_SUFFIX = ".tmp"


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write via a temp file in the same folder, then os.replace: readers never see half a file."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix="." + path.name + ".", suffix=TMP_SUFFIX)
    try:
        os.fchmod(fd, FILE_MODE)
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


def run_problem(exp_dir: Path, spec: RunSpec) -> str | None:
    """Why the stored run ``spec`` is not finished ("absent", or what is damaged), None if finished.

    Finished means: the json parses to a row whose run_key is ``spec.key`` and the npz is a whole
    zip archive (every member's CRC checks). A run killed between its two writes, a file cut short
    by a full disk or a crash of the machine, or one overwritten by hand is therefore recomputed.
    """
    runs = Path(exp_dir) / "runs"
    jpath, npath = runs / f"{spec.run_id}.json", runs / f"{spec.run_id}.npz"
    if not os.path.lexists(jpath):
        return "absent"
    return damage(jpath, npath, spec.key)


def damage(jpath: Path, npath: Path, key: str | None = None) -> str | None:
    """What is wrong with a stored run's json/npz pair (None when whole); see :func:`run_problem`."""
    if not is_regular_file(jpath):  # a FIFO in its place must not block the check
        return f"json unreadable ({file_problem(jpath)})"
    try:
        row = load_json_file(jpath)
    except UserError as exc:
        return f"json unreadable ({str(exc).split(': ', 1)[-1]})"
    if not isinstance(row, dict) or not isinstance(row.get("run_key"), str):
        return "json holds no result row"
    if (key is not None and row["run_key"] != key) or not jpath.name.endswith(f"__{row['run_key'][:12]}.json"):
        return f"json holds another run (run_key {row['run_key'][:12]})"
    problem = npz_problem(npath)
    return None if problem is None else f"npz {problem}"


def npz_problem(npath: Path) -> str | None:
    """None if ``npath`` is a whole zip archive, else what is wrong ("missing", "damaged ...")."""
    if not os.path.lexists(npath):
        return "missing"
    if not is_regular_file(npath):
        return f"damaged ({file_problem(npath)})"
    try:
        with zipfile.ZipFile(npath) as zf:
            bad = zf.testzip()
    except FileNotFoundError:
        return "missing"
    except (OSError, zipfile.BadZipFile, EOFError, ValueError, RuntimeError, NotImplementedError) as exc:
        return f"damaged ({type(exc).__name__})"
    except Exception as exc:  # noqa: BLE001 - zlib.error and friends: any failure to read it back
        return f"damaged ({type(exc).__name__})"
    return None if bad is None else f"damaged (member {bad})"


# Parsed run rows of this process, by json path: (the file's (inode, size, mtime), the row). A batch
# rebuilds runs.csv every few seconds from every json of the folder; a row is parsed once, when
# its file is new or changed (or written by this process, store_run), not at every rebuild.
_ROWS: dict[str, tuple[tuple[int, int, int], dict]] = {}
_ROWS_MAX = 200_000  # forget them all beyond this (a long-lived process over many folders)


def _signature(st: os.stat_result) -> tuple[int, int, int]:
    return st.st_ino, st.st_size, st.st_mtime_ns


def _remember(path: Path | str, st: os.stat_result, row) -> None:
    if len(_ROWS) >= _ROWS_MAX:
        _ROWS.clear()
    _ROWS[str(path)] = (_signature(st), row)


def stored_rows(runs: Path) -> Iterator[dict]:
    """The parsed json of every ``runs/*.json`` in name order (unreadable ones skipped), from
    :data:`_ROWS` where the file is unchanged. The rows are shared: callers must not modify them."""
    try:
        entries = sorted((e for e in os.scandir(runs) if e.name.endswith(".json")), key=lambda e: e.name)
    except (FileNotFoundError, NotADirectoryError):
        return
    for e in entries:
        try:
            st = e.stat()
        except OSError:
            continue
        hit = _ROWS.get(e.path)
        if hit is not None and hit[0] == _signature(st):
            yield hit[1]
            continue
        if not stat.S_ISREG(st.st_mode):  # a FIFO would block the read: damaged, and doctor says so
            continue
        try:
            row = load_json_file(e.path)
        except UserError:  # unreadable, not JSON, too large or too deep: damaged, and doctor says so
            continue
        _remember(e.path, st, row)
        yield row


def store_run(exp_dir: Path, spec: RunSpec, row: dict, npz: bytes) -> None:
    """Write a run's npz then its json, each atomically; the json marks the run finished.

    The row is also remembered with the json's stat (:data:`_ROWS`), so rebuilding runs.csv in
    this process does not parse the file back."""
    runs = Path(exp_dir) / "runs"
    atomic_write_bytes(runs / f"{spec.run_id}.npz", npz)
    jpath = runs / f"{spec.run_id}.json"
    text = json.dumps(row, default=_json_default, allow_nan=True)
    atomic_write_bytes(jpath, text.encode())
    with contextlib.suppress(OSError):
        _remember(jpath, os.stat(jpath), json.loads(text))  # the row as a reader parses it back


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
        fd = lock_file(path, block)
        if fd is None:
            return "busy"
        if not self.force and run_problem(exp_dir, spec) is None:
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


def lock_file(path: Path, block: bool) -> int | None:
    """An fd holding an exclusive flock on ``path`` (created if needed), or None if another process
    holds it (``block`` False).

    A lock file may be unlinked by its holder (a finished run) or by stale-lock cleanup while
    another process waits on it; a lock on an unlinked file guards nothing, so the lock is taken
    again until it is on the file that ``path`` names.
    """
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT, FILE_MODE)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | (0 if block else fcntl.LOCK_NB))
        except BlockingIOError:
            os.close(fd)
            return None
        try:
            same = os.stat(path).st_ino == os.fstat(fd).st_ino
        except FileNotFoundError:
            same = False
        if same:
            return fd
        os.close(fd)


def check_output_folder(exp_dir: Path) -> None:
    """Make ``exp_dir/runs`` and prove files can be written there; else UserError, one line.

    Called before any run is computed, so a folder that is a file, lies under a file, has entries
    of the wrong type, is read-only or belongs to someone else costs nothing and loses nothing.
    """
    exp_dir = Path(exp_dir)
    node = exp_dir / "runs"
    chain = [node, *node.parents]
    for d in chain:  # the first existing ancestor (or the folder itself) must be a folder
        try:
            st = os.stat(d)
        except (FileNotFoundError, NotADirectoryError):  # not there yet, or below a file: look higher
            continue
        except OSError as exc:
            raise UserError(f"output folder {d}: {exc.strerror}") from None
        if not stat.S_ISDIR(st.st_mode):
            raise UserError(f"output folder {d}: is a file, not a folder; allowed: a folder (or a path "
                            "that does not exist yet)")
        break
    for name, want_dir in (("runs", True), ("runs.csv", False), ("runs.parquet", False), ("resolved_config.yaml", False),
                           (".lock", False)):
        q = exp_dir / name
        if os.path.lexists(q):
            ok = is_dir(q) if want_dir else is_regular_file(q)
            if not ok:
                raise UserError(f"output folder {exp_dir}: {name} is {'not a folder' if want_dir else 'not a regular file'}"
                                f"; allowed: {'a folder' if want_dir else 'a file'} (move it away)")
    try:
        node.mkdir(parents=True, exist_ok=True)
        for d in (exp_dir, node):
            fd, probe = tempfile.mkstemp(dir=d, prefix=".write-probe.", suffix=TMP_SUFFIX)
            os.close(fd)
            with contextlib.suppress(FileNotFoundError):  # a concurrent cleanup may have taken it
                os.unlink(probe)
    except OSError as exc:
        where = exc.filename or exp_dir
        raise UserError(f"output folder {exp_dir}: cannot write there ({exc.strerror or type(exc).__name__}"
                        f"{'' if where == exp_dir else f': {where}'}); allowed: a folder this user can write") from None


def remove_stale_files(exp_dir: Path) -> tuple[list[Path], list[Path]]:
    """Remove lock files no process holds and temp files of writes that died; -> (locks, temps).

    A run's lock is held (flock) while the run is computed and stored, so a lock that can be taken
    without waiting belongs to a dead process, and so do the temp files of that run. The folder's
    own temp files (runs.csv, resolved_config.yaml) are written under ``.lock``.
    """
    exp_dir = Path(exp_dir)
    runs = exp_dir / "runs"
    locks, temps = [], []
    if runs.is_dir():
        for path in sorted(runs.glob("*.lock")):
            fd = lock_file(path, block=False) if path.is_file() else None
            if fd is None:
                continue
            with contextlib.suppress(OSError):
                os.unlink(path)
                locks.append(path)
            os.close(fd)
        for tmp in sorted(runs.glob(".*" + TMP_SUFFIX)):
            if ".json." not in tmp.name and ".npz." not in tmp.name:
                continue
            run_id = tmp.name[1:].split(".json.")[0].split(".npz.")[0]
            lock = runs / f"{run_id}.lock"
            fd = lock_file(lock, block=False)
            if fd is None:
                continue
            with contextlib.suppress(OSError):
                os.unlink(tmp)
                temps.append(tmp)
            with contextlib.suppress(OSError):
                os.unlink(lock)
            os.close(fd)
    if exp_dir.is_dir() and any(exp_dir.glob(".*" + TMP_SUFFIX)):
        with locked(exp_dir):
            for tmp in sorted(exp_dir.glob(".*" + TMP_SUFFIX)):
                with contextlib.suppress(OSError):
                    os.unlink(tmp)
                    temps.append(tmp)
    return locks, temps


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
