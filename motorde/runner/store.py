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
                       exists nowhere else; see :func:`rebuild_runs_csv`)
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
import copy
import csv
import fcntl
import io
import json
import os
import re
import stat
import tempfile
import threading
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Iterator

import numpy as np
import yaml

from motorde.core.errors import UserError
from motorde.core.loading import MAX_TABLE_BYTES, file_problem, is_dir, is_regular_file, load_json_file, read_bytes
from motorde.core.machine import FINGERPRINT_COLUMNS
from motorde.runner.config import (EXECUTION_KEYS, RESULTS_VERSION, hashed_params, hashed_settings, stable_hash,
                                   used_plugins)
from motorde.families import get_family

if TYPE_CHECKING:  # pandas (and pyarrow, which it loads) is imported where a frame is made: a run
    import pandas as pd  # and a worker process do not need it (~0.4 s of every process's start)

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


class _RunKeys(dict):
    """``run_key(cfg, ...)`` by (algorithm, variant, seed), for one rebuild: hashing the whole
    config once per row was most of the cost of a rebuild."""

    def __init__(self, cfg: dict):
        super().__init__()
        self.cfg = cfg

    def of(self, alg: dict, var: dict, seed: int) -> str:
        k = (alg["name"], var["name"], seed)
        if k not in self:
            self[k] = run_key(self.cfg, alg, var, seed)
        return self[k]


def _belongs(cfg: dict, row, keys: _RunKeys | None = None) -> bool:
    """Whether ``row`` is a finished run of ``cfg``: its run_key is the one this config gives
    its (algorithm, variant, seed). ``keys``: a cache of ``cfg``'s run keys."""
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
    if var is None:
        return False
    return row.get("run_key") == (run_key(cfg, alg, var, seed) if keys is None else keys.of(alg, var, seed))


# floats must come back bit for bit, so that a kept row is written back unchanged: pandas 3
# parses exactly by default (and deprecates the option), pandas 2 needs round_trip
def _exact_floats() -> dict:
    import pandas as pd

    return {} if int(pd.__version__.split(".")[0]) >= 3 else {"float_precision": "round_trip"}


REQUIRED_CSV_COLUMNS = COMMON_COLUMNS + ["run_key"]


# the store's text columns: read as text, so a key or hash of digits only keeps its leading zeros
# (and a platform hash such as 123e45678901 or a version such as 1.10 is not read as a number)
_TEXT_COLUMNS = {c: str for c in ("run_key", "config_hash", "git_commit", "motorde_version", *FINGERPRINT_COLUMNS)}
_RUN_KEY = re.compile(r"[0-9a-f]{64}")


def read_runs_csv(path: Path, required: list[str] = REQUIRED_CSV_COLUMNS) -> tuple[pd.DataFrame | None, str | None]:
    """runs.csv as a frame of its whole rows, and what is wrong with the file (None if nothing).

    runs.csv is always written whole (atomic replace), ending with a newline and one header of the
    store's columns; a file without the final newline, with rows of another length or without the
    key columns was cut short or edited, and its frame (if any) holds only the rows that are whole.
    A last row without its newline is whole when it has every field and ends with a whole run key
    (the store's last column); any other last row may be cut anywhere and is left out.
    The file is read under the loader's limits (a regular file of at most ``MAX_TABLE_BYTES``).
    """
    try:
        raw = read_bytes(path, "table", MAX_TABLE_BYTES)
    except UserError as exc:
        return None, f"unreadable ({str(exc).split(': ', 1)[-1]})"
    return parse_runs_csv(raw, required)


def parse_runs_csv(raw: bytes, required: list[str] = REQUIRED_CSV_COLUMNS) -> tuple[pd.DataFrame | None, str | None]:
    """:func:`read_runs_csv` of bytes already read."""
    import pandas as pd

    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return None, "not a text file"
    if not text.strip():
        return None, "empty"
    problems = []
    try:
        lines = list(csv.reader(io.StringIO(text)))
    except csv.Error as exc:  # a NUL byte, a field longer than csv's limit
        return None, f"unparsable ({exc})"
    header = lines[0]
    missing = [c for c in required if c not in header]
    if missing:
        return None, f"header lacks column(s) {', '.join(missing)}"
    body = lines[1:]
    if not text.endswith("\n") and body:
        last = body[-1]
        whole_last = len(last) == len(header) and header[-1] == "run_key" and bool(_RUN_KEY.fullmatch(last[-1]))
        if not whole_last:
            problems.append("cut short (no final newline)")
            body = body[:-1]  # the last row may be cut anywhere, even at a field boundary
    whole = [r for r in body if len(r) == len(header)]
    if len(whole) != len(body):
        problems.append(f"{len(body) - len(whole)} row(s) with a wrong number of fields")
    if len(whole) != len(lines) - 1 or not text.endswith("\n"):  # re-serialise the whole records
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerows([header, *whole])
        text = buf.getvalue()
    try:
        df = pd.read_csv(io.StringIO(text), dtype={c: t for c, t in _TEXT_COLUMNS.items() if c in header},
                         **_exact_floats())
    except (ValueError, pd.errors.ParserError) as exc:
        return None, f"unparsable ({type(exc).__name__})"
    return df, "; ".join(problems) or None


def _json_rows(exp_dir: Path) -> list[dict]:
    """The result rows of every readable ``runs/*.json`` (any config), by file name, each parsed
    once per process while its file is unchanged (:func:`_stored_rows`). The rows are shared:
    callers must not modify them."""
    runs = exp_dir / "runs"
    if not is_dir(runs):
        return []
    return [row for row in _stored_rows(runs)
            if isinstance(row, dict) and isinstance(row.get("run_key"), str) and row["run_key"]]


def _key(row: dict) -> str | None:
    k = row.get("run_key")
    return k if isinstance(k, str) and k else None


def _hash_of(row: dict) -> str:
    h = row.get("config_hash")
    return "" if h is None or (isinstance(h, float) and h != h) else str(h)


@dataclass
class Rebuild:
    """What :func:`rebuild_runs_csv` wrote."""

    frame: pd.DataFrame            # the rows of the current config (what the batch is about)
    other_rows: int = 0            # rows of other configs kept in runs.csv (by their config_hash)
    other_configs: int = 0         # how many other config hashes those rows have
    kept_copy: Path | None = None  # where a runs.csv that could not be read whole was kept
    problem: str | None = None     # what was wrong with it

    def warnings(self, exp_dir: Path) -> list[str]:
        if self.kept_copy is None:
            return []
        return [f"{exp_dir / 'runs.csv'} was {self.problem}: kept as {self.kept_copy.name}, and runs.csv rebuilt "
                "from the run files and the rows that could be read"]


def _keep_copy(path: Path, data: bytes) -> Path:
    """``data`` (an old runs.csv) as ``runs-unparsed-<UTC time>.csv`` beside ``path``; an identical
    copy already there is reused, an existing file is never overwritten."""
    import time

    folder = path.parent
    for old in sorted(folder.glob("runs-unparsed-*.csv")):
        with contextlib.suppress(UserError):
            if is_regular_file(old) and read_bytes(old, "table", MAX_TABLE_BYTES) == data:
                return old
    stamp = time.strftime("%Y%m%dT%H%M%SZ", time.gmtime())
    for n in range(1, 10_000):
        dest = folder / (f"runs-unparsed-{stamp}.csv" if n == 1 else f"runs-unparsed-{stamp}-{n}.csv")
        try:
            fd = os.open(dest, os.O_WRONLY | os.O_CREAT | os.O_EXCL, FILE_MODE)
        except FileExistsError:
            continue
        with os.fdopen(fd, "wb") as fh:
            fh.write(data)
            fh.flush()
            os.fsync(fh.fileno())
        return dest
    raise UserError(f"{folder}: cannot find a free name for a copy of runs.csv")


def _old_rows(exp_dir: Path) -> tuple[list[dict], Path | None, str | None]:
    """The rows of the existing runs.csv, and (kept copy, problem) when it could not be read whole.

    A file that cannot be read at all (no permission, not a regular file) stops the rebuild: it
    would be replaced without anyone having read it."""
    path = exp_dir / "runs.csv"
    if not os.path.lexists(path):
        return [], None, None
    why = file_problem(path)
    if why is not None:
        raise UserError(f"{path}: {why}; it was left as it is (move it away or fix its permissions, then run again)")
    try:
        data = read_bytes(path, "table", MAX_TABLE_BYTES)
    except UserError as exc:
        raise UserError(f"{exc}; it was left as it is") from None
    if not data.strip():
        return [], None, None
    df, problem = parse_runs_csv(data, required=[])
    if problem is None and df is not None and "run_key" in df.columns:
        return df.to_dict("records"), None, None
    if df is not None and "run_key" not in df.columns:
        problem = "without a run_key column" + (f" ({problem})" if problem else "")
    rows = df.to_dict("records") if df is not None and "run_key" in df.columns else []
    return rows, _keep_copy(path, data), problem


def rebuild_runs_csv(cfg: dict, exp_dir: Path, labels: dict | None = None) -> Rebuild:
    """Rebuild runs.csv and runs.parquet (same rows) and resolved_config.yaml, under the folder lock.

    Rows: every run json of the folder (the truth) and every row of the existing runs.csv whose
    run has no json (a committed results folder has no ``runs/``), whatever config made it. The
    current config's rows come first, in config order, with its experiment name and swept keys;
    the rows of other configs follow unchanged, grouped by ``config_hash`` in the order they were
    in. One row per run key (the json's, else the last in the file). A runs.csv that cannot be
    read whole is kept beside as it was (``runs-unparsed-<time>.csv``) and named in the result.
    """
    with locked(exp_dir):
        result = _collect(cfg, exp_dir, labels)
        atomic_write_bytes(exp_dir / "runs.csv", result[0].to_csv(index=False).encode())
        atomic_write_bytes(exp_dir / "runs.parquet", parquet_bytes(result[0]))
        text = _resolved_yaml(cfg, labels)
        target = exp_dir / "resolved_config.yaml"
        try:
            same = is_regular_file(target) and read_bytes(target, "config") == text
        except UserError:
            same = False
        if not same:  # the same config all batch long: written once, not at every rebuild
            atomic_write_bytes(target, text)
    return result[1]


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


def _stored_rows(runs: Path) -> Iterator[dict]:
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


def collect(cfg: dict, exp_dir: Path, labels: dict | None = None) -> pd.DataFrame:
    """Every row :func:`rebuild_runs_csv` would write (reads, never writes)."""
    return _collect(cfg, exp_dir, labels, keep=False)[0]


def _collect(cfg: dict, exp_dir: Path, labels: dict | None, keep: bool = True) -> tuple[pd.DataFrame, Rebuild]:
    import pandas as pd

    exp_dir = Path(exp_dir)
    json_rows = {}
    for row in _json_rows(exp_dir):
        json_rows.setdefault(row["run_key"], row)
    if keep:
        old, kept, problem = _old_rows(exp_dir)
    else:
        df, _ = read_runs_csv(exp_dir / "runs.csv", required=["run_key"]) if os.path.lexists(exp_dir / "runs.csv") \
            else (None, None)
        old, kept, problem = (df.to_dict("records") if df is not None else []), None, None
    mine: dict[str, dict] = {}
    other: dict[object, dict] = {}   # run key (or a position, for a row without one) -> row
    keys = _RunKeys(cfg)
    for k, row in json_rows.items():
        if _belongs(cfg, row, keys):
            mine[k] = row
    for i, row in enumerate(old):
        k = _key(row)
        if k is not None and k in mine:
            continue
        if k is not None and k in json_rows:
            other[k] = json_rows[k]      # the json is the truth; the row keeps its place
        elif k is not None and _belongs(cfg, row, keys):
            mine[k] = row                # no run files (a fresh clone): kept, recomputed when asked
        else:
            other[k if k is not None else ("row", i)] = row
    for k, row in json_rows.items():
        if k not in mine and k not in other:
            other[k] = row
    label_cols = list(label_columns(labels or {}))
    if mine:
        df = pd.DataFrame(list(mine.values()))
        for c, v in label_columns(labels or {}).items():
            df[c] = v
        df["experiment"] = cfg["experiment"]
        alg_order = {a["name"]: i for i, a in enumerate(cfg["algorithms"])}
        var_order = {v["name"]: j for a in cfg["algorithms"] for j, v in enumerate(a["variants"])}
        df = df.assign(_a=df["algorithm"].map(alg_order), _v=df["variant"].map(var_order))
        df = df.sort_values(["_a", "_v", "seed"]).drop(columns=["_a", "_v"]).reset_index(drop=True)
    else:
        df = pd.DataFrame(columns=COMMON_COLUMNS + label_cols)
    head = COMMON_COLUMNS + label_cols
    report = Rebuild(df, kept_copy=kept, problem=problem)
    if other:
        groups: dict[str, int] = {}
        rows = list(other.values())
        for r in rows:
            groups.setdefault(_hash_of(r), len(groups))
        rows.sort(key=lambda r: groups[_hash_of(r)])  # stable: each group keeps its order
        others = pd.DataFrame(rows)
        report.other_rows, report.other_configs = len(rows), len(groups)
        # object columns: an int column that the other rows lack must not turn into floats (1 -> 1.0)
        both = pd.concat([df.astype(object), others.astype(object)], ignore_index=True, sort=False) if len(df) \
            else others
    else:
        both = df
    first = head + [c for c in both.columns if c not in head + PROVENANCE_COLUMNS + TIMING_COLUMNS]
    order = [c for c in first if c in both.columns] + [c for c in TIMING_COLUMNS + PROVENANCE_COLUMNS
                                                      if c in both.columns]
    report.frame = df[[c for c in order if c in df.columns]]
    return both[order], report


def import_rebuild_modules() -> None:
    """Import what a runs.csv rebuild needs (pandas, pyarrow) now. A batch calls this before it
    takes over SIGINT/SIGTERM: a KeyboardInterrupt that lands inside a first import leaves a
    partially initialised module behind, and every later import of it in the process fails, so
    the rebuild that keeps the interrupted batch's runs would raise instead."""
    import pandas  # noqa: F401
    import pyarrow  # noqa: F401
    import pyarrow.parquet  # noqa: F401


def parquet_bytes(df: pd.DataFrame) -> bytes:
    """``df`` as Parquet (pyarrow): typed columns (bool, int, float with inf/NaN kept) for tools that
    read runs without parsing CSV. A column pyarrow cannot type (mixed values) is stored as text."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    try:
        table = pa.Table.from_pandas(df, preserve_index=False)
    except (pa.ArrowInvalid, pa.ArrowTypeError):
        mixed = {c: df[c].map(lambda v: None if v is None or (isinstance(v, float) and v != v) else str(v))
                 for c in df.columns if df[c].dtype == object}
        table = pa.Table.from_pandas(df.assign(**mixed), preserve_index=False)
    buf = pa.BufferOutputStream()
    pq.write_table(table, buf)
    return buf.getvalue().to_pybytes()


def write_runs_csv(cfg: dict, exp_dir: Path, labels: dict | None = None) -> pd.DataFrame:
    """:func:`rebuild_runs_csv`, returning the current config's rows."""
    return rebuild_runs_csv(cfg, exp_dir, labels).frame


_YAML: dict[str, tuple[dict, dict | None, bytes]] = {}


def _resolved_yaml(cfg: dict, labels: dict | None) -> bytes:
    """resolved_config.yaml's bytes: ``cfg`` without ``out``, the sweep point's labels added.
    Kept per config hash while ``cfg`` and ``labels`` compare equal (yaml's dump is slow)."""
    key = stable_hash([cfg, labels])
    hit = _YAML.get(key)
    if hit is not None and hit[0] == cfg and hit[1] == labels:
        return hit[2]
    resolved = {k: v for k, v in cfg.items() if k not in ("out",)}
    if labels:
        resolved["sweep_point"] = dict(labels)
    text = yaml.safe_dump(resolved, sort_keys=False).encode()
    if len(_YAML) > 1000:
        _YAML.clear()
    _YAML[key] = (copy.deepcopy(cfg), copy.deepcopy(labels), text)
    return text

