"""The DC-motor paper's tables for `motorde stats`: data quality, Tables 2-5 beside the paper,
the Wilcoxon tests of Tables 6-8 (with Holm, rank-sum and A12) and the paper's own p-values
recomputed (your own experiments and sweeps: :mod:`motorde.analysis.sweeps`). Definitions: docs/statistics.md.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from motorde.analysis import published, statistics
from motorde.analysis.results import REQUIRED_COLUMNS, Experiment
from motorde.analysis.tables import Table, compact_seeds

BOOTSTRAP_SEED = 20171029  # entropy of the explicit Generator of the A12 bootstrap CIs
EXPERIMENT_LABELS = {"exp1": "Exp 1 (MDE-IIP-NDSM)", "exp2": "Exp 2 (no memory)",
                     "exp3": "Exp 3 (no memory, min J1)", "exp4": "Exp 4"}


# --- helpers ------------------------------------------------------------------------------------

def _ratio(ours: float, paper) -> float:
    if paper is None or not isinstance(paper, (int, float)) or paper == 0 or not np.isfinite(ours):
        return float("nan")
    return float(ours) / float(paper)


def _pv(x) -> float:
    return float(x) if isinstance(x, (int, float)) else float("nan")


# --- data quality -------------------------------------------------------------------------------

def data_quality(experiments: dict[str, Experiment], metrics: dict[str, str] | None = None) -> Table:
    """Runs found, missing seeds, diverged and faulty runs per experiment, algorithm and variant.
    ``metrics``: {experiment: the row column whose inf / NaN marks a diverged / faulty run}
    (default mean_abs_error, the DC motor's)."""
    rows = []
    for name, exp in experiments.items():
        metric = (metrics or {}).get(name, "mean_abs_error")
        for alg, var in exp.configured():
            df = exp.select(alg, var)
            expected = exp.expected_seeds(alg)
            present = sorted(df["seed"].tolist())
            missing = sorted(set(expected) - set(present))
            e = pd.to_numeric(df[metric], errors="coerce").to_numpy(float)
            diverged = df["diverged"].to_numpy(bool) if "diverged" in df else np.zeros(len(df), bool)
            n_div = int((np.isinf(e) | diverged).sum())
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
    """Per-run mean |e| of the seeds both frames hold with a number, by seed; and the other seeds.
    first, second: one row per seed (load_results keeps the last of duplicates)."""
    # plain dicts: a Series lookup per seed cost ~0.1 s of a report (108 comparisons of 30 seeds)
    a = dict(zip(first["seed"].tolist(), first["mean_abs_error"].to_numpy(float).tolist()))
    b = dict(zip(second["seed"].tolist(), second["mean_abs_error"].to_numpy(float).tolist()))
    seeds = sorted(set(a) | set(b))
    both = [s for s in seeds if s in a and s in b and not (np.isnan(a[s]) or np.isnan(b[s]))]
    unpaired = [s for s in seeds if s not in both]
    return np.array([a[s] for s in both], float), np.array([b[s] for s in both], float), unpaired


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
