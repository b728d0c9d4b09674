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
store is :mod:`motorde.runner.runner`.
"""
from __future__ import annotations

import contextlib
import csv
import fcntl
import io
import json
import os
import stat
import tempfile
import threading
import zipfile
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np
import pandas as pd
import yaml

from motorde.core.errors import UserError
from motorde.core.machine import FINGERPRINT_COLUMNS
from motorde.runner.config import EXECUTION_KEYS, RESULTS_VERSION, hashed_settings, stable_hash, used_plugins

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
    alg = {"name": algorithm["name"], "params": algorithm.get("params", {})}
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
    try:
        row = json.loads(jpath.read_bytes())
    except (OSError, ValueError) as exc:  # JSONDecodeError and UnicodeDecodeError are ValueErrors
        return f"json unreadable ({type(exc).__name__})"
    if not isinstance(row, dict) or not isinstance(row.get("run_key"), str):
        return "json holds no result row"
    if (key is not None and row["run_key"] != key) or not jpath.name.endswith(f"__{row['run_key'][:12]}.json"):
        return f"json holds another run (run_key {row['run_key'][:12]})"
    problem = npz_problem(npath)
    return None if problem is None else f"npz {problem}"


def npz_problem(npath: Path) -> str | None:
    """None if ``npath`` is a whole zip archive, else what is wrong ("missing", "damaged ...")."""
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
    for name, want_dir in (("runs", True), ("runs.csv", False), ("resolved_config.yaml", False), (".lock", False)):
        q = exp_dir / name
        if os.path.lexists(q):
            ok = q.is_dir() if want_dir else q.is_file()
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


REQUIRED_CSV_COLUMNS = COMMON_COLUMNS + ["run_key"]


def read_runs_csv(path: Path, required: list[str] = REQUIRED_CSV_COLUMNS) -> tuple[pd.DataFrame | None, str | None]:
    """runs.csv as a frame of its whole rows, and what is wrong with the file (None if nothing).

    runs.csv is always written whole (atomic replace), ending with a newline and one header of the
    store's columns; a file without the final newline, with rows of another length or without the
    key columns was cut short or edited, and its frame (if any) holds only the rows that are whole.
    """
    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        return None, f"unreadable ({exc.strerror or type(exc).__name__})"
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError:
        return None, "not a text file"
    if not text.strip():
        return None, "empty"
    problems = []
    if not text.endswith("\n"):
        problems.append("cut short (no final newline)")
    lines = list(csv.reader(io.StringIO(text)))
    header = lines[0]
    missing = [c for c in required if c not in header]
    if missing:
        return None, f"header lacks column(s) {', '.join(missing)}"
    body = lines[1:]
    if problems and body:
        body = body[:-1]  # the last row may be cut anywhere, even at a field boundary
    whole = [r for r in body if len(r) == len(header)]
    if len(whole) != len(body):
        problems.append(f"{len(body) - len(whole)} row(s) with a wrong number of fields")
    if len(whole) != len(lines) - 1:  # re-serialise the whole records (fields may hold newlines)
        buf = io.StringIO()
        csv.writer(buf, lineterminator="\n").writerows([header, *whole])
        text = buf.getvalue()
    try:
        df = pd.read_csv(io.StringIO(text), **_EXACT_FLOATS)
    except (ValueError, pd.errors.ParserError) as exc:
        return None, f"unparsable ({type(exc).__name__})"
    return df, "; ".join(problems) or None


def _rows_without_run_files(cfg: dict, exp_dir: Path, have: set[str]) -> list[dict]:
    """Rows of the existing runs.csv that belong to ``cfg`` but whose per-run files are absent
    (a committed results folder, or a deleted ``runs/``). Rebuilding runs.csv keeps them, so a
    partial batch never drops finished runs; a run computed again replaces its row."""
    path = exp_dir / "runs.csv"
    if not path.is_file():
        return []
    old, _ = read_runs_csv(path)
    if old is None:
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
    """Rebuild runs.csv and runs.parquet (same rows) and resolved_config.yaml from the per-run
    files, under the folder lock."""
    with locked(exp_dir):
        df = collect(cfg, exp_dir, labels)
        atomic_write_bytes(exp_dir / "runs.csv", df.to_csv(index=False).encode())
        atomic_write_bytes(exp_dir / "runs.parquet", parquet_bytes(df))
        resolved = {k: v for k, v in cfg.items() if k not in ("out",)}
        if labels:
            resolved["sweep_point"] = dict(labels)
        atomic_write_bytes(exp_dir / "resolved_config.yaml",
                           yaml.safe_dump(resolved, sort_keys=False).encode())
    return df

