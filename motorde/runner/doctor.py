"""`motorde doctor RESULTS [--fix]`: check a results folder and repair what is safe to repair.

For every experiment folder (one holding ``runs/`` or ``runs.csv``) it looks for:

* ``damaged``    a run json that does not parse, or whose npz is missing or not a whole archive
                 (:func:`motorde.runner.store.damage`); --fix moves the pair to ``damaged/``
                 (the next `motorde run` recomputes the run);
* ``orphan``     an npz without its json (a run killed between its two writes); --fix removes it;
* ``stale-lock`` a ``runs/*.lock`` no process holds; --fix removes it (``busy-lock``: held, left);
* ``temp``       a temp file of a write that died; --fix removes it;
* ``foreign``    a run whose key is not the one the folder's resolved_config.yaml gives it (made
                 by another config into the same folder); reported only, never removed;
* ``csv``        runs.csv unreadable, cut short, with a wrong header, missing finished runs or
                 holding rows of another config; --fix rebuilds it from the json files, unless that
                 would drop rows that exist nowhere else;
* ``config``     no usable resolved_config.yaml (keys cannot be checked); reported only.
* ``platform``   the platform fingerprints (``core.machine``) the folder's runs were computed on,
                 with their run counts; a note, shown beside this machine's fingerprint.

Nothing is deleted that holds a finished run.
"""
from __future__ import annotations

import contextlib
import json
import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from motorde.core.errors import UserError
from motorde.core.machine import FINGERPRINT_COLUMNS, describe
from motorde.runner.store import (_belongs, damage, lock_file, read_runs_csv, remove_stale_files,
                                       write_runs_csv)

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
    if not results.exists():
        raise UserError(f"results folder {results}: not found")
    if not results.is_dir():
        raise UserError(f"results folder {results}: is not a folder")
    own = [results] if (results / "runs").is_dir() or (results / "runs.csv").is_file() else []
    try:
        subs = sorted(p for p in results.iterdir() if p.is_dir() and ((p / "runs").is_dir() or (p / "runs.csv").is_file()))
    except OSError as exc:
        raise UserError(f"results folder {results}: {exc.strerror}") from None
    return own + subs


def _folder_config(exp_dir: Path) -> tuple[dict | None, str | None]:
    from motorde.runner.config import parse_config_text, read_config_text, resolve_points

    path = exp_dir / "resolved_config.yaml"
    if not path.exists():
        return None, "no resolved_config.yaml: run keys not checked"
    try:
        raw = parse_config_text(read_config_text(path), str(path))
        if not isinstance(raw, dict):
            return None, "resolved_config.yaml is not a mapping: run keys not checked"
        return resolve_points(raw)[1][0].cfg, None
    except UserError as exc:
        return None, f"resolved_config.yaml not usable ({exc}): run keys not checked"


def _free(lock: Path) -> bool:
    """True if no process holds ``lock`` (taking and dropping it); the file is left as it was."""
    fd = lock_file(lock, block=False)
    if fd is None:
        return False
    os.close(fd)
    return True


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
            if not _free(lock):
                found.append(Finding("busy-lock", lock, "held by a running process; left alone"))
        for j in sorted(runs.glob("*.json")):
            npz = j.with_suffix(".npz")
            if j.stem in locks and not _free(runs / f"{j.stem}.lock"):
                continue  # being written right now
            problem = damage(j, npz)
            if problem:
                f = Finding("damaged", j, problem + "; the next run recomputes it")
                if fix:
                    dest = exp_dir / "damaged"
                    dest.mkdir(exist_ok=True)
                    for q in (j, npz):
                        if q.exists():
                            shutil.move(str(q), dest / q.name)
                    f.fixed = True
                found.append(f)
                continue
            row = json.loads(j.read_bytes())
            rows[row["run_key"]] = row
            if cfg is not None and not _belongs(cfg, row):
                found.append(Finding("foreign", j, "run key not given by this folder's resolved_config.yaml "
                                     "(made by another config); left alone"))
        for npz in sorted(runs.glob("*.npz")):
            if npz.with_suffix(".json").exists() or npz.with_suffix(".json").is_symlink():
                continue
            lock = runs / f"{npz.stem}.lock"
            if lock.exists() and not _free(lock):
                continue
            f = Finding("orphan", npz, "npz without its json (a run killed while being stored)")
            if fix:
                with contextlib.suppress(OSError):
                    npz.unlink()
                    f.fixed = True
            found.append(f)
        stale = [p for p in sorted(runs.glob("*.lock")) if _free(p)]
        temps = [p for p in sorted(runs.glob(".*.tmp"))] + sorted(exp_dir.glob(".*.tmp"))
        if fix:
            removed_locks, removed_tmps = remove_stale_files(exp_dir)
        else:
            removed_locks, removed_tmps = [], []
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
    orphan_rows = 0
    if not path.exists():
        if rows:
            problems.append(f"missing, {len(rows)} finished run(s) in runs/")
    else:
        df, problem = read_runs_csv(path)
        if problem:
            problems.append(problem)
        if df is not None:
            keys = set(df["run_key"].astype(str))
            mine = {k for k, r in rows.items() if cfg is None or _belongs(cfg, r)}
            if mine - keys:
                problems.append(f"{len(mine - keys)} finished run(s) have no row")
            if cfg is not None:
                foreign = [r for r in df.to_dict("records") if not _belongs(cfg, r)]
                orphan_rows = sum(1 for r in foreign if str(r["run_key"]) not in rows)
                if foreign:
                    problems.append(f"{len(foreign)} row(s) of another config")
    if not problems:
        return []
    f = Finding("csv", path, "; ".join(problems))
    if fix:
        if cfg is None:
            f.detail += "; not rebuilt (no usable resolved_config.yaml)"
        elif orphan_rows:
            f.detail += f"; not rebuilt ({orphan_rows} of those rows exist nowhere else)"
        else:
            write_runs_csv(cfg, exp_dir)
            f.fixed = True
    return [f]


def doctor(results: Path, fix: bool = False) -> list[Finding]:
    """Findings for every experiment folder under ``results`` (UserError if it is no folder)."""
    out: list[Finding] = []
    for exp_dir in experiment_folders(results):
        out += examine(exp_dir, fix)
    return out
