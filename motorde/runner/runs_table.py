"""runs.csv (and runs.parquet) of one experiment folder: read, parsed, and rebuilt from the stored
runs without ever dropping a row that exists nowhere else (:func:`rebuild_runs_csv`).

The rows of the current config come first, then those of every other config that ran in the
folder, grouped by their ``config_hash``; a runs.csv that cannot be read whole is kept as
``runs-unparsed-<time>.csv``. The folder's layout and the run keys are
:mod:`motorde.runner.store`'s.
"""
from __future__ import annotations

import contextlib
import copy
import csv
import io
import os
import re
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import yaml

from motorde.core.errors import UserError
from motorde.core.loading import MAX_TABLE_BYTES, file_problem, is_dir, is_regular_file, read_bytes
from motorde.core.machine import FINGERPRINT_COLUMNS
from motorde.runner.config import stable_hash

if TYPE_CHECKING:  # pandas (and pyarrow, which it loads) is imported where a frame is made: a run
    import pandas as pd  # and a worker process do not need it (~0.4 s of every process's start)

from motorde.runner.store import (COMMON_COLUMNS, FILE_MODE, PROVENANCE_COLUMNS, TIMING_COLUMNS, atomic_write_bytes,
                                   label_columns, locked, run_key, stored_rows)


class RunKeys(dict):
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


def belongs(cfg: dict, row, keys: RunKeys | None = None) -> bool:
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
    once per process while its file is unchanged (:func:`motorde.runner.store.stored_rows`). The rows are shared:
    callers must not modify them."""
    runs = exp_dir / "runs"
    if not is_dir(runs):
        return []
    return [row for row in stored_rows(runs)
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
    keys = RunKeys(cfg)
    for k, row in json_rows.items():
        if belongs(cfg, row, keys):
            mine[k] = row
    for i, row in enumerate(old):
        k = _key(row)
        if k is not None and k in mine:
            continue
        if k is not None and k in json_rows:
            other[k] = json_rows[k]      # the json is the truth; the row keeps its place
        elif k is not None and belongs(cfg, row, keys):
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

