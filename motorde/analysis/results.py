"""Result loading for `motorde stats`: ``<results>/<experiment>/runs.csv`` (+ per-run npz).

Partial results are expected: an unreadable runs.csv falls back to ``runs/*.json``, rows
without a seed are dropped, duplicate (algorithm, variant, seed) rows keep the last, and every
such repair is named in ``warnings``.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from functools import lru_cache
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from motorde.core.errors import UserError
from motorde.core.machine import FINGERPRINT_COLUMNS
from motorde.runner.config import flatten

REQUIRED_COLUMNS = ("experiment", "algorithm", "variant", "seed", "mean_abs_error")
SHIPPED_CONFIGS = Path(__file__).resolve().parents[2] / "configs"  # the repository's configs/
NOT_SETTINGS = ("experiment", "seeds", "jobs", "backend", "scheduler", "out", "description", "sweep", "sweep_point")


@lru_cache(maxsize=None)
def _shipped(folder: str) -> dict:
    """{experiment: resolved config} of the top-level ``configs/*.yaml`` (calibration configs left out)."""
    from motorde.runner.config import load_yaml, resolve_config
    from motorde.families.cvt.calibration import is_calibration_config

    out = {}
    for path in sorted(Path(folder).glob("*.yaml")):
        try:
            raw = load_yaml(path)
            if isinstance(raw, dict) and not is_calibration_config(raw) and not raw.get("sweep"):
                cfg = resolve_config(raw)
                out.setdefault(cfg["experiment"], (path.name, cfg))
        except UserError:
            continue
    return out


def shipped_config(name: str) -> tuple[str, dict] | None:
    """(file name, resolved config) of the shipped config of experiment ``name``, if any."""
    return _shipped(str(SHIPPED_CONFIGS)).get(name)


def settings_diff(cfg: dict, reference: dict) -> list[str]:
    """Dotted keys of ``cfg`` whose values differ from ``reference`` (execution keys ignored). A key
    ``cfg`` lacks is not a difference: its runs predate that option, which ran at its default."""
    a = {k: v for k, v in flatten(cfg).items() if k.split(".")[0] not in NOT_SETTINGS}
    b = {k: v for k, v in flatten(reference).items() if k.split(".")[0] not in NOT_SETTINGS}
    return sorted(k for k in a if a[k] != b.get(k))


def _infer_family(df: pd.DataFrame) -> str:
    """The family a runs.csv came from, by its columns (when no resolved config was kept)."""
    cols = set(df.columns)
    if "mean_abs_error" in cols:
        return "dc_motor"
    if {"problem", "igd"} <= cols:
        return "benchmarks"
    if cols & {"phi1", "phi1_min"}:
        return "cvt"
    return "dc_motor"


class ArrayCache:
    """The per-run arrays the report drew, kept in ``report/figure_data.npz`` so the report can be
    redrawn where the per-run npz files are not (they are git-ignored: a fresh clone).

    Keys are ``<experiment>/<run_id>/<array>``; a run id holds its run_key's first 12 hex digits,
    so a cached array is only used for the very run it came from. Only the arrays a figure read
    are kept (``record``), and the file is written byte-for-byte reproducibly (fixed zip times).
    """

    def __init__(self, sources=()):
        self.stored: dict[str, dict[str, np.ndarray]] = {}  # run prefix -> {array: value}, first source wins
        for src in sources:
            try:
                with np.load(src) as z:
                    for n in z.files:
                        prefix, _, key = n.rpartition("/")
                        arrays = self.stored.setdefault(prefix, {})
                        if key not in arrays:  # a later source's copy would be dropped: do not inflate it
                            arrays[key] = z[n]
            except (OSError, ValueError, EOFError):
                continue
        self.used: dict[str, np.ndarray] = {}

    def get(self, prefix: str) -> dict | None:
        """{array: value} cached for ``<experiment>/<run_id>`` or None."""
        return dict(self.stored[prefix]) if prefix in self.stored else None

    def record(self, prefix: str, key: str, value) -> None:
        self.used[f"{prefix}/{key}"] = np.asarray(value)

    def write(self, path: Path) -> Path | None:
        import io
        import zipfile

        if not self.used:
            return None
        buf = io.BytesIO()
        with zipfile.ZipFile(buf, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            for name in sorted(self.used):
                arr = io.BytesIO()
                np.lib.format.write_array(arr, np.ascontiguousarray(self.used[name]), allow_pickle=False)
                info = zipfile.ZipInfo(name + ".npy", date_time=(1980, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                zf.writestr(info, arr.getvalue())
        Path(path).write_bytes(buf.getvalue())
        return Path(path)


class _Recording(dict):
    """A run's arrays that note each one read into the cache."""

    def __init__(self, data: dict, cache: ArrayCache, prefix: str):
        super().__init__(data)
        self._cache, self._prefix = cache, prefix

    def __getitem__(self, key):
        value = super().__getitem__(key)
        self._cache.record(self._prefix, key, value)
        return value


@dataclass
class Experiment:
    name: str
    dir: Path
    runs: pd.DataFrame
    config: dict = field(default_factory=dict)
    source: str = "runs.csv"
    config_source: str = ""      # resolved_config.yaml, or the shipped config whose config_hash matches
    cache: "ArrayCache | None" = None  # the report's figure cache, set by build_report
    _selected: tuple | None = field(default=None, repr=False, compare=False)  # (runs, {(alg, var): rows})

    @property
    def is_sweep_point(self) -> bool:
        return bool(self.config.get("sweep_point")) or "__" in self.name

    def paper_match(self) -> tuple[bool, str]:
        """Whether these runs used the shipped paper config of their experiment; else why not.

        Compared on the resolved settings (execution keys such as seeds left out), or, when no
        resolved config was kept, on the runs' config_hash."""
        if self.is_sweep_point:
            return False, "a sweep point"
        shipped = shipped_config(self.name)
        if shipped is None:
            return False, f"no shipped config configs/{self.name}.yaml"
        fname, ref = shipped
        if self.config_source.startswith("configs/"):
            return True, ""
        if self.config_source == "resolved_config.yaml":
            diff = settings_diff(self.config, ref)
            if diff:
                more = f" and {len(diff) - 6} more" if len(diff) > 6 else ""
                return False, f"settings differ from configs/{fname}: {', '.join(diff[:6])}{more}"
            return True, ""
        return False, "no resolved_config.yaml and the config_hash differs from the shipped config's"

    @property
    def family(self) -> str:
        return str(self.config.get("family", "dc_motor"))

    def u_bounds(self) -> tuple[float, float]:
        ct = self.config.get("controller", {}) or {}
        return float(ct.get("u_min", np.nan)), float(ct.get("u_max", np.nan))

    def select(self, algorithm: str, variant: str | None = None) -> pd.DataFrame:
        """The rows of one algorithm (and variant). Shared between calls: read it, do not modify it.

        One report asks for the same groups several hundred times (tables, tests, claims,
        figures; ~1 ms each); they are kept per ``runs`` frame, so replacing ``runs`` (as the
        reading study's seed cut does) starts afresh and nothing outlives this object."""
        if self._selected is None or self._selected[0] is not self.runs:
            self._selected = (self.runs, {})
        memo = self._selected[1]
        key = (algorithm, variant)
        if key not in memo:
            df = self.runs[self.runs["algorithm"] == algorithm]
            memo[key] = df[df["variant"] == variant] if variant is not None else df
        return memo[key]

    def configured(self) -> list[tuple[str, str]]:
        """(algorithm, variant) pairs of the resolved config, else those present in runs."""
        pairs = []
        for alg in self.config.get("algorithms", []) or []:
            for var in alg.get("variants", []) or [{"name": alg.get("name")}]:
                pairs.append((str(alg.get("name")), str(var.get("name"))))
        for a, v in self.runs[["algorithm", "variant"]].drop_duplicates().itertuples(index=False):
            if (a, v) not in pairs:
                pairs.append((a, v))
        return pairs

    def expected_seeds(self, algorithm: str) -> list[int]:
        if algorithm in ("oracle", "nominal") and not any((self.config.get("plant", {}) or {}).get("noise_std", [0]) or [0]):
            return [0]
        n = self.config.get("seeds")
        present = set(int(s) for s in self.runs["seed"].dropna())
        upto = max([int(n)] if isinstance(n, int) else [0]) if n is not None else 0
        return sorted(set(range(upto)) | present) if upto else sorted(present)

    def npz_path(self, row) -> Path | None:
        slug = str(row["variant"]).replace("/", "-")
        stem = f"{row['algorithm']}__{slug}__s{int(row['seed']):03d}__"
        key = row.get("run_key") if hasattr(row, "get") else None
        if isinstance(key, str) and key:
            p = self.dir / "runs" / f"{stem}{key[:12]}.npz"
            if p.exists():
                return p
        hits = sorted((self.dir / "runs").glob(stem + "*.npz"))
        return hits[0] if hits else None

    def run_id(self, row) -> str:
        slug = str(row["variant"]).replace("/", "-")
        key = row.get("run_key") if hasattr(row, "get") else None
        return f"{row['algorithm']}__{slug}__s{int(row['seed']):03d}__{str(key or '')[:12]}"

    def load_arrays(self, row) -> dict | None:
        """The run's per-run arrays: its npz, else the report's figure cache (``cache``)."""
        p = self.npz_path(row)
        data = None
        if p is not None:
            try:
                with np.load(p) as z:
                    data = {k: z[k] for k in z.files}
            except (OSError, ValueError, EOFError):
                data = None
        prefix = f"{self.name}/{self.run_id(row)}"
        if data is None and self.cache is not None:
            data = self.cache.get(prefix)
        if data is None or self.cache is None:
            return data
        return _Recording(data, self.cache, prefix)


def _read_runs(exp_dir: Path, warnings: list[str]) -> tuple[pd.DataFrame | None, str]:
    from motorde.runner.store import COMMON_COLUMNS, REQUIRED_CSV_COLUMNS, read_runs_csv

    csv = exp_dir / "runs.csv"
    partial = None
    if csv.exists():
        # Beside per-run files the csv is the store's own and must carry its run keys (a header
        # without them was edited, and the json files are read instead); a table alone, made
        # elsewhere, needs only the identity columns the statistics group by.
        store = any((exp_dir / "runs").glob("*.json"))
        partial, problem = read_runs_csv(csv, required=REQUIRED_CSV_COLUMNS if store else COMMON_COLUMNS)
        if problem is None:
            return pd.read_csv(csv), "runs.csv"  # parsed as before, so report numbers stay as they were
        warnings.append(f"{exp_dir.name}: runs.csv {problem}; reading runs/*.json instead")
    rows = []
    for p in sorted((exp_dir / "runs").glob("*.json")):
        try:
            rows.append(json.loads(p.read_text()))
        except (OSError, json.JSONDecodeError, UnicodeDecodeError):
            warnings.append(f"{exp_dir.name}: {p.name} unreadable, skipped")
    if rows:
        warnings.append(f"{exp_dir.name}: no usable runs.csv; {len(rows)} run(s) read from runs/*.json")
        return pd.DataFrame(rows), "runs/*.json"
    if partial is not None and len(partial):
        warnings.append(f"{exp_dir.name}: no runs/*.json; only the {len(partial)} whole row(s) of runs.csv used")
        return partial, "runs.csv (whole rows)"
    return None, ""


def _coerce(df: pd.DataFrame) -> pd.DataFrame:
    df = df.copy()
    df["seed"] = pd.to_numeric(df["seed"], errors="coerce")
    df = df[df["seed"].notna()].copy()
    df["seed"] = df["seed"].astype(int)
    for col in ("mean_abs_error", "max_abs_error", "std_abs_error", "n_error_samples", "mean_nds", "u_min",
                "u_max", "u_violations", "infeasible_choices"):
        if col in df:
            df[col] = pd.to_numeric(df[col].replace({"inf": np.inf, "-inf": -np.inf}), errors="coerce")
    if "diverged" in df:
        df["diverged"] = df["diverged"].map(lambda v: str(v).strip().lower() in ("true", "1", "1.0"))
    else:
        df["diverged"] = False
    df["algorithm"] = df["algorithm"].astype(str)
    df["variant"] = df["variant"].astype(str)
    return df


def platforms(frame: pd.DataFrame) -> pd.DataFrame:
    """The platform fingerprints (``core.machine``) of a runs frame: one row per fingerprint, with
    its parts and run count, most runs first; rows made before runs carried one are ``unrecorded``."""
    if frame.empty:
        return pd.DataFrame(columns=FINGERPRINT_COLUMNS + ["runs"])
    fp = pd.DataFrame({c: frame[c] if c in frame else np.nan for c in FINGERPRINT_COLUMNS}, index=frame.index)
    fp = fp.astype(object).where(fp.notna(), "unrecorded").astype(str)
    counts = fp.value_counts(sort=False).rename("runs").reset_index()
    return counts.sort_values(["runs", "platform"], ascending=[False, True], ignore_index=True)


def platform_note(frame: pd.DataFrame) -> str | None:
    """A sentence naming the fingerprints when the runs of ``frame`` come from more than one
    (their last bits may differ: docs/reproduction.md, "Same numbers on another machine")."""
    table = platforms(frame)
    if len(table) < 2:
        return None
    parts = [f"{r.platform} ({r.runs} run(s): {r.cpu_isa}, BLAS {r.blas_core}, numpy {r.numpy_version}, "
             f"scipy {r.scipy_version}, numba {r.numba_version})" for r in table.itertuples()]
    return (f"the runs come from {len(table)} platform fingerprints, so their last bits may differ "
            f"(docs/reproduction.md, 'Same numbers on another machine'): " + "; ".join(parts))


def load_results(results_dir: Path, warnings: list[str] | None = None) -> dict[str, Experiment]:
    """Every ``<results_dir>/<experiment>/`` holding runs; UserError when there is none."""
    warnings = [] if warnings is None else warnings
    results_dir = Path(results_dir)
    if not results_dir.exists():
        raise UserError(f"results dir {results_dir}: not found")
    if not results_dir.is_dir():
        raise UserError(f"results dir {results_dir}: is not a directory")
    out: dict[str, Experiment] = {}
    for exp_dir in sorted(p for p in results_dir.iterdir() if p.is_dir()):
        if not ((exp_dir / "runs.csv").exists() or (exp_dir / "runs").is_dir()):
            continue
        df, source = _read_runs(exp_dir, warnings)
        if df is None:
            warnings.append(f"{exp_dir.name}: no runs found")
            continue
        cfg, cfg_source = {}, ""
        rc = exp_dir / "resolved_config.yaml"
        if rc.exists():
            try:
                cfg = yaml.safe_load(rc.read_text()) or {}
                cfg_source = "resolved_config.yaml"
            except (OSError, yaml.YAMLError):
                warnings.append(f"{exp_dir.name}: resolved_config.yaml unreadable")
        if not cfg:
            # resolved_config.yaml is git-ignored: on a fresh clone the shipped config stands in,
            # but only when it hashes to the config_hash the runs were made with
            from motorde.runner.config import config_hash

            shipped = shipped_config(exp_dir.name)
            hashes = set(df["config_hash"].dropna().astype(str)) if "config_hash" in df else set()
            if shipped is not None and hashes == {config_hash(shipped[1])}:
                # seeds is not in the hash: the runs present say how many there were
                cfg = {k: v for k, v in shipped[1].items() if k != "seeds"}
                cfg_source = f"configs/{shipped[0]} (same config_hash)"
            else:
                cfg = {"family": _infer_family(df)}
        # Other families (CVT, benchmarks) share only the common columns.
        required = REQUIRED_COLUMNS if str(cfg.get("family", "dc_motor")) == "dc_motor" else REQUIRED_COLUMNS[:4]
        missing = [c for c in required if c not in df.columns]
        if missing:
            warnings.append(f"{exp_dir.name}: {source} lacks column(s) {', '.join(missing)}; skipped")
            continue
        df = _coerce(df)
        dup = df.duplicated(["algorithm", "variant", "seed"], keep="last")
        if dup.any():
            warnings.append(f"{exp_dir.name}: {int(dup.sum())} duplicate (algorithm, variant, seed) row(s); "
                            "the last of each is used")
            df = df[~dup]
        out[exp_dir.name] = Experiment(exp_dir.name, exp_dir, df.reset_index(drop=True), cfg, source, cfg_source)
    if not out:
        raise UserError(f"results dir {results_dir}: no <experiment>/runs.csv found")
    return out
