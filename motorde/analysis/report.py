"""`motorde stats`: read ``<results>/<experiment>/runs.csv`` (+ per-run npz) and write the report.

Output layout (``out``, default ``<results>/report``):
  tables/<name>.{csv,md,tex}   Tables 2-8 beside the paper, data quality, p-value check, claims
  figures/<name>.{png,pdf}     Figs 2-4, box plots, p_bar(t) vs p(t)
  claims.csv                   C1-C6 (+ CVT claims when that report is available)
  REPORT.md                    everything pulled together

Partial results are expected: missing experiments, variants and seeds are named, diverged (inf)
and faulty (NaN) runs are counted, and everything that can be computed still is.
"""
from __future__ import annotations

import importlib
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd
import yaml

from motorde.analysis import published, statistics
from motorde.analysis.tables import Table, to_markdown, write_table
from motorde.core.errors import UserError

REQUIRED_COLUMNS = ("experiment", "algorithm", "variant", "seed", "mean_abs_error")
BOOTSTRAP_SEED = 20171029  # entropy of the explicit Generator of the A12 bootstrap CIs
EXPERIMENT_LABELS = {"exp1": "Exp 1 (MDE-IIP-NDSM)", "exp2": "Exp 2 (no memory)",
                     "exp3": "Exp 3 (no memory, min J1)", "exp4": "Exp 4"}


# --- loading ------------------------------------------------------------------------------------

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
        if algorithm == "oracle" and not any((self.config.get("plant", {}) or {}).get("noise_std", [0]) or [0]):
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


# --- helpers ------------------------------------------------------------------------------------

def compact_seeds(seeds) -> str:
    """[0, 1, 2, 5, 7, 8] -> '0-2, 5, 7-8'."""
    s = sorted(set(int(x) for x in seeds))
    parts, i = [], 0
    while i < len(s):
        j = i
        while j + 1 < len(s) and s[j + 1] == s[j] + 1:
            j += 1
        parts.append(str(s[i]) if i == j else f"{s[i]}-{s[j]}")
        i = j + 1
    return ", ".join(parts)


def _ratio(ours: float, paper) -> float:
    if paper is None or not isinstance(paper, (int, float)) or paper == 0 or not np.isfinite(ours):
        return float("nan")
    return float(ours) / float(paper)


def _pv(x) -> float:
    return float(x) if isinstance(x, (int, float)) else float("nan")


# --- data quality -------------------------------------------------------------------------------

def data_quality(experiments: dict[str, Experiment]) -> Table:
    rows = []
    for name, exp in experiments.items():
        for alg, var in exp.configured():
            df = exp.select(alg, var)
            expected = exp.expected_seeds(alg)
            present = sorted(df["seed"].tolist())
            missing = sorted(set(expected) - set(present))
            e = df["mean_abs_error"].to_numpy(float)
            n_div = int((np.isinf(e) | df["diverged"].to_numpy(bool)).sum())
            rows.append({"experiment": name, "algorithm": alg, "variant": var, "runs": len(df),
                         "expected": len(expected), "missing seeds": "not run" if df.empty else compact_seeds(missing),
                         "diverged": n_div, "faulty (NaN)": int(np.isnan(e).sum()),
                         "u violations (runs)": int((df.get("u_violations", pd.Series(dtype=float)) > 0).sum())})
    frame = pd.DataFrame(rows, columns=["experiment", "algorithm", "variant", "runs", "expected", "missing seeds",
                                        "diverged", "faulty (NaN)", "u violations (runs)"])
    return Table("data_quality", "Runs found per experiment, algorithm and variant", frame,
                 ["Missing seeds are named; 'not run' = configured but no run found. Diverged runs "
                  "(mean error inf) are excluded from mean/std/best and make Worst inf; NaN rows are faulty."])


# --- Tables 2-5 ---------------------------------------------------------------------------------

def performance_tables(experiments: dict[str, Experiment]) -> tuple[list[Table], dict]:
    """Tables 2-5 beside the paper. Also returns {(exp, alg, var): Summary}."""
    summaries: dict = {}
    tables = []
    for tname in published.PERFORMANCE_TABLES:
        pub = published.performance_table(tname)
        ename = pub["experiment"]
        exp = experiments.get(ename)
        keys = [(r.get("algorithm", pub.get("algorithm", "mde")), r["variant"], r) for r in pub["rows"]]
        if exp is not None:
            for alg, var in exp.configured():
                if not any(k[0] == alg and k[1] == var for k in keys) and not exp.select(alg, var).empty:
                    keys.append((alg, var, None))
        rows = []
        for alg, var, prow in keys:
            df = exp.select(alg, var) if exp is not None else pd.DataFrame(columns=list(REQUIRED_COLUMNS))
            s = statistics.summarise(df["mean_abs_error"], df.get("std_abs_error", np.nan * df["mean_abs_error"]),
                                     df.get("n_error_samples", np.nan * df["mean_abs_error"]),
                                     df.get("mean_nds"))
            summaries[(ename, alg, var)] = s
            prow = prow or {}
            row = {"variant": var if alg in ("mde",) or var != alg else alg, "runs": s.n_runs,
                   "diverged": s.n_diverged}
            for col, ours in (("mean", s.mean), ("std", s.std), ("best", s.best), ("worst", s.worst),
                              ("mean_nds", s.mean_nds)):
                paper = prow.get(col)
                row[col] = ours
                row[f"{col} (paper)"] = _pv(paper)
                row[f"{col} ratio"] = _ratio(ours, paper)
            row["std of run means"] = s.std_of_means
            row["paper flags"] = ", ".join(prow.get("flags", []) or []) if prow else "not in paper"
            rows.append(row)
        frame = pd.DataFrame(rows)
        notes = [f"Paper: {pub['caption']}", "Ratio = reproduction / paper. std = pooled std of |e(t)| over time "
                 "and runs (docs/statistics.md)."]
        flagged = [r for r in pub["rows"] if r.get("flags")]
        for r in flagged:
            notes.append(f"Flagged paper row {r['variant']}: {', '.join(published.flag_meaning(f) for f in r['flags'])}"
                         + (f" ({r['note']})" if r.get("note") else ""))
        if exp is None:
            notes.append(f"{ename} not found in the results: only the paper's values are shown.")
        tables.append(Table(f"{tname}_{ename}", f"Table {tname[5:]}: {EXPERIMENT_LABELS.get(ename, ename)}, "
                            "mean(|e|) per variant", frame, notes))
    return tables, summaries


# --- Tables 6-8 ---------------------------------------------------------------------------------

@dataclass
class Comparison:
    table: str
    variant: str                 # the Exp 1 variant
    against: dict                # {experiment, algorithm, variant}
    paper: dict
    test: statistics.SignedRank | None
    p_holm: float = float("nan")
    p_ranksum: float = float("nan")
    a12: float = float("nan")
    a12_ci: tuple = (float("nan"), float("nan"))
    missing: str = ""
    available: bool = False

    @property
    def label(self) -> str:
        a = self.against
        other = a["variant"] if a["algorithm"] == "mde" else a["algorithm"]
        return f"{self.variant} vs {a['experiment']}:{other}"


def _paired(first: pd.DataFrame, second: pd.DataFrame) -> tuple[np.ndarray, np.ndarray, list[int]]:
    a = first.set_index("seed")["mean_abs_error"]
    b = second.set_index("seed")["mean_abs_error"]
    seeds = sorted(set(a.index) | set(b.index))
    both = [s for s in seeds if s in a.index and s in b.index and not (np.isnan(a[s]) or np.isnan(b[s]))]
    unpaired = [s for s in seeds if s not in both]
    return a.loc[both].to_numpy(float), b.loc[both].to_numpy(float), unpaired


def comparisons(experiments: dict[str, Experiment], n_boot: int = 2000) -> dict[str, list[Comparison]]:
    out = {}
    for ti, tname in enumerate(published.WILCOXON_TABLES):
        pub = published.wilcoxon_table(tname)
        first_exp = experiments.get(pub["first"])
        rows = []
        for ri, prow in enumerate(pub["rows"]):
            ag = prow["against"]
            c = Comparison(tname, prow["variant"], ag, prow, None)
            other_exp = experiments.get(ag["experiment"])
            if first_exp is None or other_exp is None:
                c.missing = f"{pub['first'] if first_exp is None else ag['experiment']} not found"
                rows.append(c)
                continue
            f = first_exp.select("mde", prow["variant"])
            s = other_exp.select(ag["algorithm"], ag["variant"])
            if f.empty or s.empty:
                c.missing = "no runs of " + (f"{pub['first']}:{prow['variant']}" if f.empty else
                                             f"{ag['experiment']}:{ag['variant']}")
                rows.append(c)
                continue
            a, b, unpaired = _paired(f, s)
            c.missing = compact_seeds(unpaired)
            if a.size:
                c.available = True
                c.test = statistics.wilcoxon_signed_rank(a, b)
            fa, sb = f["mean_abs_error"].to_numpy(float), s["mean_abs_error"].to_numpy(float)
            c.p_ranksum = statistics.rank_sum_p(fa, sb)
            c.a12 = statistics.a12(sb, fa)   # P(an Exp 1 run has the smaller error)
            rng = np.random.default_rng([BOOTSTRAP_SEED, ti, ri])
            c.a12_ci = statistics.a12_bootstrap_ci(sb, fa, rng, n_boot=n_boot)
            rows.append(c)
        adj = statistics.holm([c.test.p if c.test is not None else np.nan for c in rows])
        for c, p in zip(rows, adj):
            c.p_holm = float(p)
        out[tname] = rows
    return out


def wilcoxon_tables(comps: dict[str, list[Comparison]]) -> list[Table]:
    tables = []
    for tname, rows in comps.items():
        pub = published.wilcoxon_table(tname)
        recs = []
        for c in rows:
            t = c.test
            recs.append({"comparison": c.label, "pairs": t.n_pairs if t else 0, "R+": t.r_plus if t else np.nan,
                         "R-": t.r_minus if t else np.nan, "p": t.p if t else np.nan, "p Holm": c.p_holm,
                         "method": t.method if t else "", "R+ (paper)": c.paper["r_plus"],
                         "R- (paper)": c.paper["r_minus"], "p (paper)": c.paper["p"],
                         "rank-sum p": c.p_ranksum, "A12": c.a12, "A12 CI low": c.a12_ci[0],
                         "A12 CI high": c.a12_ci[1], "unpaired / missing": c.missing,
                         "paper flags": ", ".join(c.paper.get("flags", []) or [])})
        frame = pd.DataFrame(recs)
        notes = [f"Paper: {pub['caption']}",
                 "Two-sided signed-rank test on per-run mean |e| paired by seed; R+ = ranks where Exp 1 has the "
                 "smaller error. Holm over the rows of this table. Rank-sum = Mann-Whitney U (independent samples). "
                 "A12 = P(Exp 1 run has the smaller error), 95% percentile-bootstrap CI."]
        tables.append(Table(f"{tname}_wilcoxon", f"Table {tname[5:]}: Wilcoxon signed-rank tests", frame, notes))
    return tables


# --- the paper's own p-values, recomputed -------------------------------------------------------

def pvalue_check_rows() -> list[dict]:
    """From n = 30 and each printed R+ (Tables 6-8), the exact two-sided p beside the printed p."""
    n = published.n_runs()
    total = n * (n + 1) // 2
    rows = []
    for tname in published.WILCOXON_TABLES:
        for prow in published.wilcoxon_table(tname)["rows"]:
            rp, rm, printed = prow["r_plus"], prow["r_minus"], prow["p"]
            p = statistics.exact_signed_rank_p(rp, n)
            match = statistics.compare_printed(p, printed)
            expl = ""
            if rp + rm != total:
                p_m = statistics.exact_signed_rank_p(rm, n)
                m_m = statistics.compare_printed(p_m, printed)
                expl = (f"R+ + R- = {rp + rm} != {total}. The exact p from R+ = {rp} (R- = {total - rp}) is "
                        f"{p:.3g} ({match}); from R- = {rm} (R+ = {total - rm}) it is {p_m:.3g} ({m_m}).")
                if match != "mismatch" and m_m == "mismatch":
                    expl += f" The printed p fits R+, so R- is the misprint (it should be {total - rp})."
            elif match == "last-digit":
                expl = (f"exact p = {p:.5g}; the printed {printed} is one unit off in its last digit "
                        "(neither rounded nor truncated): a rounding slip in the paper.")
            elif match == "truncated":
                expl = "printed value is the exact p truncated (not rounded) to the printed digits"
            elif match == "mismatch":
                expl = "does not match the exact p"
            rows.append({"table": tname[5:], "comparison": f"{prow['variant']} vs "
                         f"{prow['against']['experiment']}:{prow['against']['variant']}", "n": n, "R+": rp,
                         "R-": rm, "R+ + R-": rp + rm, "printed p": printed, "exact p from R+": p,
                         "match": match, "explanation": expl})
    return rows


def pvalue_check_table() -> Table:
    return Table("pvalue_check", "The paper's Tables 6-8: exact two-sided p recomputed from n = 30 and R+",
                 pd.DataFrame(pvalue_check_rows()),
                 ["match: rounded / truncated = the printed p equals the exact p rounded / truncated to the "
                  "printed digits; last-digit = within one unit of the last printed digit."])


# --- orchestration ------------------------------------------------------------------------------

@dataclass
class ReportResult:
    out_dir: Path
    tables: list[Table]
    claims: list[dict]
    figures: list[Path]
    warnings: list[str]
    experiments: list[str]
    cvt_tables: list[Path] = field(default_factory=list)  # stems of tables/cvt_*.{csv,md,tex}


def _cvt_claims(results_dir: Path, out_dir: Path, experiments: dict[str, Experiment],
                warnings: list[str], written: list[Path]) -> list[dict]:
    """The CVT claims rows; the CVT tables and figures written go to ``written`` (stems)."""
    cvt_present = [e for e in experiments.values() if "cvt" in e.family.lower() or e.name.lower().startswith("cvt")]
    try:
        mod = importlib.import_module("motorde.analysis.cvt_report")
    except ImportError:
        if cvt_present:
            warnings.append("CVT results found but motorde.analysis.cvt_report is not available; CVT claims skipped")
        return []
    if not cvt_present:
        return []
    try:
        rows = mod.write_cvt_report(results_dir, out_dir, written=written)
        return [dict(r) for r in (rows or [])]
    except Exception as exc:  # noqa: BLE001 - another module's failure must not sink this report
        warnings.append(f"CVT report failed ({type(exc).__name__}: {exc}); CVT claims skipped")
        return []


def sweep_tables(experiments: dict[str, Experiment]) -> list[Table]:
    """One table per swept base experiment: mean_abs_error per sweep point, algorithm and variant.

    Sweep points are experiments whose resolved config holds ``sweep_point`` (issue 7); they are
    grouped by the part of the name before the first ``__``.
    """
    groups: dict[str, list[Experiment]] = {}
    for exp in experiments.values():
        if exp.config.get("sweep_point"):
            groups.setdefault(exp.name.split("__")[0], []).append(exp)
    tables = []
    for base, members in groups.items():
        rows = []
        for exp in members:
            point = {k: (v if not isinstance(v, (list, dict)) else json.dumps(v))
                     for k, v in exp.config["sweep_point"].items()}
            for (alg, var), g in exp.runs.groupby(["algorithm", "variant"], sort=False):
                e = g["mean_abs_error"].to_numpy(float)
                fin = e[np.isfinite(e)]
                rows.append({**point, "algorithm": alg, "variant": var, "runs": len(g),
                             "diverged": int(g["diverged"].sum()),
                             "mean_abs_error": float(fin.mean()) if fin.size else np.inf,
                             "best": float(fin.min()) if fin.size else np.inf,
                             "worst": float(fin.max()) if fin.size else np.inf})
        tables.append(Table(f"sweep_{base}", f"{base}: mean_abs_error per sweep point", pd.DataFrame(rows)))
    return tables


def benchmark_tables(others: dict[str, Experiment]) -> list[Table]:
    """Median hypervolume and IGD per problem and optimiser for static benchmark experiments."""
    tables = []
    for name, exp in others.items():
        if exp.family != "benchmarks":
            continue
        df = exp.runs
        keys = [c for c in ("problem", "algorithm", "variant") if c in df.columns]
        metrics = [c for c in ("hypervolume", "igd") if c in df.columns]
        if not metrics:
            continue
        frame = df.groupby(keys, sort=False)[metrics].agg(["median", "min", "max", "count"])
        frame.columns = [f"{m}_{a}" for m, a in frame.columns]
        tables.append(Table(f"{name}_indicators", f"{name}: hypervolume and IGD over seeds (median, min, max)",
                            frame.reset_index()))
    return tables


def build_report(results_dir: Path, out: Path | None = None, n_boot: int = 2000,
                 figures: bool = True) -> ReportResult:
    from motorde.analysis import claims as claims_mod

    results_dir = Path(results_dir)
    warnings: list[str] = []
    everything = load_results(results_dir, warnings)
    experiments = {k: v for k, v in everything.items() if v.family == "dc_motor"}
    others = {k: v for k, v in everything.items() if v.family != "dc_motor"}
    out_dir = Path(out) if out is not None else results_dir / "report"
    if out_dir.exists() and not out_dir.is_dir():
        raise UserError(f"--out {out_dir}: exists and is not a directory")
    tdir, fdir = out_dir / "tables", out_dir / "figures"
    tdir.mkdir(parents=True, exist_ok=True)
    fdir.mkdir(parents=True, exist_ok=True)

    dq = data_quality(experiments)
    perf, summaries = performance_tables(experiments)
    comps = comparisons(experiments, n_boot=n_boot)
    wil = wilcoxon_tables(comps)
    pcheck = pvalue_check_table()
    claim_rows = claims_mod.evaluate(experiments, summaries, comps)
    cvt_files: list[Path] = []
    claim_rows += _cvt_claims(results_dir, out_dir, everything, warnings, cvt_files)
    cvt_tables = [p for p in cvt_files if p.parent == tdir]
    claims_table = Table("claims", "Claims of the paper and their verdicts", pd.DataFrame(
        claim_rows, columns=["claim", "statement", "verdict", "evidence"] +
        sorted({k for r in claim_rows for k in r} - {"claim", "statement", "verdict", "evidence"})))
    tables = [dq, *perf, *wil, pcheck, *sweep_tables(experiments), *benchmark_tables(others), claims_table]
    for t in tables:
        write_table(t, tdir)
    claims_table.frame.to_csv(out_dir / "claims.csv", index=False)

    fig_paths: list[Path] = []
    if figures:
        from motorde.analysis import figures as figs
        fig_paths = figs.all_figures(experiments, fdir, warnings)
    # the CVT figures are drawn by the CVT report whether or not the DC-motor figures are wanted
    fig_paths += [p.with_suffix(ext) for p in cvt_files if p.parent == fdir for ext in (".png", ".pdf")]

    n_div = int(sum(r["diverged"] for r in dq.frame.to_dict("records")))
    if n_div:
        warnings.append(f"{n_div} diverged run(s) (see data_quality)")
    md_path = _write_markdown(out_dir, results_dir, everything, tables, claims_table, fig_paths, warnings, cvt_tables)
    from motorde.analysis.readings import report_sections  # the reading study's outputs, when present
    extra = report_sections(results_dir, out_dir)
    if extra:
        md_path.write_text(md_path.read_text(encoding="utf-8") + "\n".join(extra) + "\n", encoding="utf-8")
    return ReportResult(out_dir, tables, claim_rows, fig_paths, warnings, list(experiments), cvt_tables)


def _provenance(experiments: dict[str, Experiment]) -> list[str]:
    lines = []
    for name, exp in experiments.items():
        df = exp.runs
        bits = [f"{len(df)} run(s) from {exp.source}"]
        for col in ("git_commit", "config_hash", "motorde_version"):
            if col in df:
                vals = sorted(set(str(v) for v in df[col].dropna()))
                bits.append(f"{col} {', '.join(vals[:3])}{' …' if len(vals) > 3 else ''}")
        lo, hi = exp.u_bounds()
        if np.isfinite(lo):
            clip = (exp.config.get("plant", {}) or {}).get("clip_u")
            bits.append(f"u bounds [{lo:g}, {hi:g}] V, clip_u {clip}")
        tf = (exp.config.get("plant", {}) or {}).get("t_final")
        if tf is not None:
            bits.append(f"t_final {tf:g} s")
        lines.append(f"- **{name}**: " + "; ".join(bits))
    return lines


def _write_markdown(out_dir: Path, results_dir: Path, experiments, tables: list[Table], claims_table: Table,
                    fig_paths: list[Path], warnings: list[str], cvt_tables: list[Path]) -> Path:
    by = {t.name: t for t in tables}
    has_dc = any(e.family == "dc_motor" for e in experiments.values())
    papers = [name for present, name in ((has_dc, "DC-motor on-line controller tuning (IEEE Access 2017)"),
                                          (bool(cvt_tables), "CVT concurrent design (IJNME 2007)")) if present]
    md = ["# Reproduction report" + (f": {'; '.join(papers)}" if papers else ""), "",
          f"Results: `{results_dir}`. Generated by `motorde stats`. Definitions: `docs/statistics.md`.", "",
          "## Provenance", "", *_provenance(experiments), ""]
    if warnings:
        md += ["## Warnings", "", *[f"- {w}" for w in warnings], ""]
    md += ["## Claims", "", to_markdown(claims_table, heading=False), ""]
    if has_dc:  # the DC-motor sections only when there are DC-motor results
        md += ["## Data quality", "", to_markdown(by["data_quality"], heading=False), "",
               "## Tables 2-5: performance beside the paper", ""]
        for t in tables:
            if t.name.startswith(("table2", "table3", "table4", "table5")):
                md += [to_markdown(t), ""]
        md += ["## Tables 6-8: Wilcoxon signed-rank tests", ""]
        for t in tables:
            if t.name.endswith("_wilcoxon"):
                md += [to_markdown(t), ""]
    md += ["## The paper's p-values recomputed", "", to_markdown(by["pvalue_check"]), ""]
    if cvt_tables:
        md += ["## CVT concurrent design (IJNME 2007): Tables I-IV", "",
               "Definitions and readings: `docs/reproduction-cvt.md`.", ""]
        order = ["cvt_table_I", "cvt_table_II", "cvt_table_III", "cvt_table_IV"]  # the paper's order first
        for stem in sorted(cvt_tables, key=lambda p: (order.index(p.name) if p.name in order else len(order), p.name)):
            md += [f"### {stem.name}", "", stem.with_suffix(".md").read_text(encoding="utf-8").strip(), ""]
    md += ["## Figures", ""]
    for p in fig_paths:
        if p.suffix == ".png":
            rel = p.relative_to(out_dir)
            md += [f"![{p.stem}]({rel.as_posix()})", "", f"`{rel.as_posix()}` (also `.pdf`)", ""]
    if not fig_paths:
        md += ["No figures were produced.", ""]
    md += ["## Files", "", "Every table is in `tables/` as `.csv`, `.md` and `.tex`; claims also in `claims.csv`.", ""]
    path = out_dir / "REPORT.md"
    path.write_text("\n".join(md), encoding="utf-8")
    return path
