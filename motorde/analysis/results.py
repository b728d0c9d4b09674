"""Result loading for `motorde stats`: ``<results>/<experiment>/runs.csv`` (+ per-run npz).

Partial results are expected: an unreadable runs.csv falls back to ``runs/*.json``, rows
without a seed are dropped, duplicate (algorithm, variant, seed) rows keep the last, and every
such repair is named in ``warnings``.
"""
from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from motorde.core.errors import UserError

REQUIRED_COLUMNS = ("experiment", "algorithm", "variant", "seed", "mean_abs_error")


@dataclass
class Experiment:
    name: str
    dir: Path
    runs: pd.DataFrame
    config: dict = field(default_factory=dict)
    source: str = "runs.csv"

    @property
    def family(self) -> str:
        return str(self.config.get("family", "dc_motor"))

    def u_bounds(self) -> tuple[float, float]:
        ct = self.config.get("controller", {}) or {}
        return float(ct.get("u_min", np.nan)), float(ct.get("u_max", np.nan))

    def select(self, algorithm: str, variant: str | None = None) -> pd.DataFrame:
        df = self.runs[self.runs["algorithm"] == algorithm]
        if variant is not None:
            df = df[df["variant"] == variant]
        return df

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

    def load_arrays(self, row) -> dict | None:
        p = self.npz_path(row)
        if p is None:
            return None
        try:
            with np.load(p) as z:
                return {k: z[k] for k in z.files}
        except (OSError, ValueError, EOFError):
            return None


def _read_runs(exp_dir: Path, warnings: list[str]) -> tuple[pd.DataFrame | None, str]:
    csv = exp_dir / "runs.csv"
    if csv.exists():
        try:
            return pd.read_csv(csv), "runs.csv"
        except (OSError, pd.errors.ParserError, pd.errors.EmptyDataError, UnicodeDecodeError) as exc:
            warnings.append(f"{exp_dir.name}: runs.csv unreadable ({type(exc).__name__}); trying runs/*.json")
    rows = []
    for p in sorted((exp_dir / "runs").glob("*.json")):
        try:
            rows.append(json.loads(p.read_text()))
        except (OSError, json.JSONDecodeError, UnicodeDecodeError):
            warnings.append(f"{exp_dir.name}: {p.name} unreadable, skipped")
    if rows:
        warnings.append(f"{exp_dir.name}: no usable runs.csv; {len(rows)} run(s) read from runs/*.json")
        return pd.DataFrame(rows), "runs/*.json"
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
        cfg = {}
        rc = exp_dir / "resolved_config.yaml"
        if rc.exists():
            try:
                cfg = yaml.safe_load(rc.read_text()) or {}
            except (OSError, yaml.YAMLError):
                warnings.append(f"{exp_dir.name}: resolved_config.yaml unreadable")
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
        out[exp_dir.name] = Experiment(exp_dir.name, exp_dir, df.reset_index(drop=True), cfg, source)
    if not out:
        raise UserError(f"results dir {results_dir}: no <experiment>/runs.csv found")
    return out
