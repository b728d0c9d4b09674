"""`motorde doctor RESULTS [--fix]`: check a results folder and repair what is safe to repair.

For every experiment folder (one holding ``runs/`` or ``runs.csv``) it looks for:

* ``damaged``    a run json that does not parse, or whose npz is missing or not a whole archive
                 (:func:`motorde.runner.store.damage`); --fix moves the pair to ``damaged/``
                 (the next `motorde run` recomputes the run);
* ``orphan``     an npz without its json (a run killed between its two writes); --fix removes it;
* ``stale-lock`` a ``runs/*.lock`` no process holds; --fix removes it (``busy-lock``: held, left);
* ``temp``       a temp file of a write that died; --fix removes it;
* ``foreign``    a run whose key is not the one the folder's resolved_config.yaml gives it (made
                 by another config into the same folder); reported only, never removed (its row
                 stays in runs.csv under its own config_hash);
* ``csv``        runs.csv unreadable, cut short, with a wrong header, without a row for a stored
                 run, with a run key on more than one row, or a runs.parquet that disagrees with
                 it; --fix rebuilds both (:func:`motorde.runner.store.rebuild_runs_csv`, which
                 never drops a row that exists nowhere else and keeps a file it cannot read whole
                 beside the new one);
* ``other-configs`` rows of other configs in runs.csv (kept, by config_hash); a note;
* ``kept-csv``   a ``runs-unparsed-*.csv`` a rebuild kept (rows it could not read); a note;
* ``config``     no usable resolved_config.yaml (keys cannot be checked); reported only;
* ``odd``        a lock path that is not a regular file (a FIFO, a folder); reported only;
* ``platform``   the platform fingerprints (``core.machine``) the folder's runs were computed on,
                 with their run counts; a note, shown beside this machine's fingerprint.

Nothing is deleted that holds a finished run.
"""
from __future__ import annotations

import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from motorde.core.errors import UserError
from motorde.core.loading import MAX_TABLE_BYTES, file_problem, is_dir, is_regular_file, load_json_file, read_bytes
from motorde.core.machine import FINGERPRINT_COLUMNS, describe
from motorde.runner.store import (_belongs, damage, lock_file, read_runs_csv, rebuild_runs_csv,
                                       remove_stale_files)

FIXABLE = {"damaged", "orphan", "stale-lock", "temp", "csv"}


@dataclass
class Finding:
    kind: str
    path: Path
    detail: str
    fixed: bool = False

    def line(self) -> str:
        return f"{self.kind}: {self.path}: {self.detail}" + (" (fixed)" if self.fixed else "")


def experiment_folders(results: Path) -> list[Path]:
    results = Path(results)
    why = file_problem(results)
    if why is not None and why != "is a directory":
        raise UserError(f"results folder {results}: {'not found' if why == 'file not found' else why}")
    if why is None:
        raise UserError(f"results folder {results}: is not a folder")

    def holds_runs(p: Path) -> bool:
        return is_dir(p / "runs") or os.path.lexists(p / "runs.csv")

    own = [results] if holds_runs(results) else []
    try:
        subs = sorted(p for p in results.iterdir() if is_dir(p) and holds_runs(p))
    except OSError as exc:
        raise UserError(f"results folder {results}: {exc.strerror}") from None
    return own + subs


def _folder_config(exp_dir: Path) -> tuple[dict | None, str | None]:
    from motorde.runner.config import parse_config_text, read_config_text, resolve_points

    path = exp_dir / "resolved_config.yaml"
    if not os.path.lexists(path):
        return None, "no resolved_config.yaml: run keys not checked"
    try:
        raw = parse_config_text(read_config_text(path), str(path))
        if not isinstance(raw, dict):
            return None, "resolved_config.yaml is not a mapping: run keys not checked"
        return resolve_points(raw)[1][0].cfg, None
    except UserError as exc:
        return None, f"resolved_config.yaml not usable ({exc}): run keys not checked"


def _free(lock: Path) -> bool | None:
    """True if no process holds ``lock`` (taking and dropping it), False if one does, None if it
    cannot be told (the folder is read-only, say); the file is left as it was."""
    try:
        fd = lock_file(lock, block=False)
    except OSError:
        return None
    if fd is None:
        return False
    os.close(fd)
    return True


def _not_fixed(exc: OSError) -> str:
    return f"; not fixed ({exc.strerror or type(exc).__name__})"


def examine(exp_dir: Path, fix: bool = False) -> list[Finding]:
    """Findings for one experiment folder; with ``fix`` the fixable ones are repaired."""
    found: list[Finding] = []
    runs = exp_dir / "runs"
    cfg, why = _folder_config(exp_dir)
    if why:
        found.append(Finding("config", exp_dir, why))
    rows: dict[str, dict] = {}
    if runs.is_dir():
        locks = {p.stem for p in runs.glob("*.lock")}
        for lock in sorted(runs.glob("*.lock")):
            if not is_regular_file(lock):
                found.append(Finding("odd", lock, f"{file_problem(lock)}; left alone (move it away)"))
                continue
            free = _free(lock)
            if free is None:
                found.append(Finding("odd", lock, "cannot be checked (the folder is not writable); left alone"))
            elif not free:
                found.append(Finding("busy-lock", lock, "held by a running process; left alone"))
        for j in sorted(runs.glob("*.json")):
            npz = j.with_suffix(".npz")
            if j.stem in locks and is_regular_file(runs / f"{j.stem}.lock") and _free(runs / f"{j.stem}.lock") is False:
                continue  # being written right now
            problem = damage(j, npz)
            if problem:
                f = Finding("damaged", j, problem + "; the next run recomputes it")
                if fix:
                    dest = exp_dir / "damaged"
                    try:
                        dest.mkdir(exist_ok=True)
                        for q in (j, npz):
                            if os.path.lexists(q):
                                shutil.move(str(q), dest / q.name)
                        f.fixed = True
                    except OSError as exc:
                        f.detail += _not_fixed(exc)
                found.append(f)
                continue
            row = load_json_file(j)
            rows[row["run_key"]] = row
            if cfg is not None and not _belongs(cfg, row):
                found.append(Finding("foreign", j, "run key not given by this folder's resolved_config.yaml "
                                     "(made by another config); left alone, its row kept in runs.csv"))
        for npz in sorted(runs.glob("*.npz")):
            if npz.with_suffix(".json").exists() or npz.with_suffix(".json").is_symlink():
                continue
            lock = runs / f"{npz.stem}.lock"
            if is_regular_file(lock) and _free(lock) is False:
                continue
            f = Finding("orphan", npz, "npz without its json (a run killed while being stored)")
            if fix:
                try:
                    npz.unlink()
                    f.fixed = True
                except OSError as exc:
                    f.detail += _not_fixed(exc)
            found.append(f)
        stale = [p for p in sorted(runs.glob("*.lock")) if is_regular_file(p) and _free(p)]
        temps = [p for p in sorted(runs.glob(".*.tmp"))] + sorted(exp_dir.glob(".*.tmp"))
        removed_locks, removed_tmps = [], []
        if fix and (stale or temps):
            try:
                removed_locks, removed_tmps = remove_stale_files(exp_dir)
            except OSError:
                pass  # each is then reported not fixed
        for p in stale:
            found.append(Finding("stale-lock", p, "lock no process holds", fixed=p in removed_locks))
        for p in temps:
            found.append(Finding("temp", p, "temp file of a write that died", fixed=p in removed_tmps))
    found += _check_csv(exp_dir, cfg, rows, fix)
    found += _platform_notes(exp_dir, rows)
    return found


def _platform_notes(exp_dir: Path, rows: dict[str, dict]) -> list[Finding]:
    """One ``platform`` note per fingerprint among the folder's runs (the json rows, else runs.csv)."""
    records = list(rows.values())
    if not records and (exp_dir / "runs.csv").is_file():
        df, _ = read_runs_csv(exp_dir / "runs.csv")
        records = [] if df is None else df.to_dict("records")
    counts: dict[tuple, int] = {}
    for r in records:
        key = tuple(str(r.get(c)) if r.get(c) is not None and r.get(c) == r.get(c) else "unrecorded"
                    for c in FINGERPRINT_COLUMNS)
        counts[key] = counts.get(key, 0) + 1
    notes = []
    for key, n in sorted(counts.items(), key=lambda kv: -kv[1]):
        fp = dict(zip(FINGERPRINT_COLUMNS, key))
        notes.append(Finding("platform", exp_dir, f"{n} run(s) on {describe(fp)}"))
    return notes


def _check_csv(exp_dir: Path, cfg: dict | None, rows: dict[str, dict], fix: bool) -> list[Finding]:
    path = exp_dir / "runs.csv"
    problems: list[str] = []
    notes: list[Finding] = []
    for kept in sorted(exp_dir.glob("runs-unparsed-*.csv")):
        notes.append(Finding("kept-csv", kept, "a runs.csv a rebuild could not read whole, kept as it was; rows "
                             "missing from runs.csv may be in it"))
    if not os.path.lexists(path):
        if rows:
            problems.append(f"missing, {len(rows)} finished run(s) in runs/")
    else:
        df, problem = read_runs_csv(path)
        if problem:
            problems.append(problem)
        if df is not None:
            keys = df["run_key"].astype(str)
            missing = set(rows) - set(keys)
            if missing:
                problems.append(f"{len(missing)} stored run(s) have no row")
            dup = int(keys.duplicated().sum())
            if dup:
                problems.append(f"{dup} run key(s) on more than one row")
            problems += _parquet_problems(exp_dir, keys)
            if cfg is not None and "config_hash" in df:
                from motorde.runner.config import config_hash

                mine = config_hash(cfg)
                hashes = df["config_hash"].astype(str)
                others = sorted(set(hashes) - {mine})
                n = int((hashes != mine).sum())
                if others:
                    notes.append(Finding("other-configs", path, f"{n} row(s) of {len(others)} other config(s) "
                                         f"(config_hash {', '.join(others[:3])}{' ...' if len(others) > 3 else ''}); "
                                         "kept; `motorde stats` uses the rows of resolved_config.yaml's config"))
    if not problems:
        return notes
    f = Finding("csv", path, "; ".join(problems))
    if fix:
        if cfg is None:
            f.detail += "; not rebuilt (no usable resolved_config.yaml)"
        else:
            try:
                res = rebuild_runs_csv(cfg, exp_dir)
            except (UserError, OSError) as exc:
                f.detail += f"; not rebuilt ({exc.strerror if isinstance(exc, OSError) and exc.strerror else exc})"
            else:
                f.fixed = True
                if res.kept_copy is not None:
                    f.detail += f"; the old file was kept as {res.kept_copy.name}"
                    notes.append(Finding("kept-csv", res.kept_copy, "the old runs.csv, kept as it was"))
    return [f, *notes]


def _parquet_problems(exp_dir: Path, keys) -> list[str]:
    """What is wrong with runs.parquet beside a readable runs.csv (its run keys, in order)."""
    path = exp_dir / "runs.parquet"
    if not os.path.lexists(path):
        return []  # derived, git-ignored: a fresh clone has none
    why = file_problem(path)
    if why is not None:
        return [f"runs.parquet {why}"]
    try:
        import io

        import pyarrow.parquet as pq

        table = pq.read_table(io.BytesIO(read_bytes(path, "table", MAX_TABLE_BYTES)))
        pkeys = [str(k) for k in table.column("run_key").to_pylist()] if "run_key" in table.column_names else None
    except Exception as exc:  # noqa: BLE001 - any failure to read it back: damaged
        return [f"runs.parquet unreadable ({type(exc).__name__})"]
    if pkeys is None:
        return ["runs.parquet has no run_key column"]
    if pkeys != list(keys):
        return [f"runs.parquet disagrees with runs.csv ({len(pkeys)} row(s) against {len(keys)})"]
    return []


def doctor(results: Path, fix: bool = False) -> list[Finding]:
    """Findings for every experiment folder under ``results`` (UserError if it is no folder)."""
    out: list[Finding] = []
    for exp_dir in experiment_folders(results):
        out += examine(exp_dir, fix)
    return out
