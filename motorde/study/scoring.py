"""Scoring a reading of the papers, and the reading-robustness study's effects (issue 12).

One design point is one results folder holding Exp 1-4 (and optionally the CVT runs). Scoring
it (:func:`score_point`) is the only place that reads its runs; everything after works on the
table of scores (design.csv), so the study's conclusions can be recomputed from the committed
csv alone.

Scores of a point (columns of design.csv):

  verdict_<claim>   the claims module's verdict (C1-C6; D1 when the point has CVT runs)
  stat_<claim>      a continuous statistic of that claim, for the effects:
                    C1-C4: mean over the paper's comparisons of (R+ - R-) / (R+ + R-) of the
                           signed-rank test, +1 when Exp 1 wins every pair (Tables 6-8);
                    C5:    (rank of rand/2/dir - rank of current-to-rand/1) / (n - 1) in Exp 1,
                           +1 when current-to-rand/1 is best and rand/2/dir worst;
                    C6:    fraction of NSGA-II runs exceeding the u bounds minus that of Exp 1;
                    D1:    the number of Table II goal-attainment runs that converge (CVT runs).
  fid_*             the fidelity score's parts, from motorde.analysis.fidelity (docs/statistics.md):
                    median |log(ours/paper)| of mean |e| over Tables 2-5 (fid_log_mean), the
                    Spearman rho of the variant order per table, the median ours/paper of
                    mean_nds (fid_nds_ratio), the number of C1-C6 reproduced.
  fit_loss          what the fitted reading minimises: the mean over the cells of Tables 2 and
                    3 (mean, std, best, worst, mean_nds; rows whose numbers are flagged as
                    damaged left out) of |log(ours/paper)|, each capped at log(100) and a
                    missing or diverged cell counted at the cap. Tables 4-5, 6-8, the claims
                    and the figures are not in it: they are the hold-out.
  exp1_within       Exp 1 variants with mean |e| within [0.8, 1.25] x Table 2.

Main effect of a factor on a response: mean over the points at its +1 level minus the mean at
its -1 level (a balanced two-level design makes this the least-squares main effect).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable

import numpy as np
import pandas as pd

from motorde.analysis import claims as claims_mod
from motorde.analysis import fidelity, published

DC_CLAIMS = ("C1", "C2", "C3", "C4", "C5", "C6")
# the CVT start-sensitivity claim; the claims module of the CVT report names it
CVT_CLAIM_IDS = {"D1": ("D1", "cvt_ga_start_sensitivity")}
ALL_CLAIMS = DC_CLAIMS + tuple(CVT_CLAIM_IDS)
LOG_CAP = math.log(100.0)
WITHIN = (0.8, 1.25)
FIT_COLUMNS = ("mean", "std", "best", "worst", "mean_nds")
DAMAGED_FLAGS = fidelity.GARBLED_FLAGS  # numbers unusable or row uncertain: left out of the fit too
N_BOOT = 100  # the A12 bootstrap CIs are not used by any claim; keep the scoring cheap


# --- one point ----------------------------------------------------------------------------------

def _abslog(ours: float, paper) -> float:
    if not isinstance(paper, (int, float)) or paper <= 0 or not np.isfinite(ours) or ours <= 0:
        return LOG_CAP
    return min(abs(math.log(float(ours) / float(paper))), LOG_CAP)


def _rank_effect(recs: list) -> float:
    vals = [(c.test.r_plus - c.test.r_minus) / (c.test.r_plus + c.test.r_minus) for c in recs
            if c.test is not None and np.isfinite(c.test.r_plus) and (c.test.r_plus + c.test.r_minus) > 0]
    return float(np.mean(vals)) if vals else float("nan")


def _c5_stat(summaries: dict) -> float:
    ms = {v: (s.n_diverged / s.n_runs, s.mean if np.isfinite(s.mean) else np.inf)
          for (e, a, v), s in summaries.items() if e == "exp1" and a == "mde" and s.n_runs}
    order = sorted(ms, key=lambda v: ms[v])
    if len(order) < 2 or "rand/2/dir" not in order or "current-to-rand/1" not in order:
        return float("nan")
    return (order.index("rand/2/dir") - order.index("current-to-rand/1")) / (len(order) - 1)


def _c6_stat(experiments: dict) -> float:
    def frac(exp, alg):
        if exp is None or "u_violations" not in exp.runs:
            return float("nan")
        v = exp.select(alg)["u_violations"].fillna(0)
        return float((v > 0).mean()) if len(v) else float("nan")
    return frac(experiments.get("exp4"), "nsga2") - frac(experiments.get("exp1"), "mde")


def fidelity_parts(summaries: dict, claim_rows: list[dict]) -> dict[str, float]:
    """The fidelity parts (the fidelity module's score), the fit loss and the Exp 1 count of one
    point (see the module docstring)."""
    sc = fidelity.score(summaries, claim_rows)
    out: dict[str, float] = {f"fid_spearman_{t}": rho for t, (rho, _) in sc["spearman"].items()}
    out["fid_log_mean"] = sc["log_ratio"][0]
    out["fid_nds_ratio"] = sc["nds_ratio"][0]
    out["fid_claims_reproduced"] = float(sc["claims_reproduced"])
    fit_cells = []
    within = 0
    for tname in ("table2", "table3"):
        pub = published.performance_table(tname)
        for row in pub["rows"]:
            s = summaries.get((pub["experiment"], row.get("algorithm", pub.get("algorithm", "mde")), row["variant"]))
            ran = s is not None and s.n_runs > 0
            if not DAMAGED_FLAGS & set(row.get("flags", []) or []):
                for col in FIT_COLUMNS:
                    if row.get(col) is not None:
                        fit_cells.append(_abslog(getattr(s, col) if ran else float("nan"), row[col]))
            if tname == "table2" and ran and np.isfinite(s.mean) and WITHIN[0] <= s.mean / row["mean"] <= WITHIN[1]:
                within += 1
    out["fit_loss"] = float(np.mean(fit_cells)) if fit_cells else float("nan")
    out["exp1_within"] = float(within)
    return out


def score_point(results_dir: Path, scratch: Path | None = None, seeds: dict[str, int] | None = None,
                cvt_cache: dict | None = None, summaries_out: dict | None = None) -> dict:
    """Verdicts, claim statistics and fidelity parts of the results folder of one reading.

    ``seeds``: {experiment: n} scores only runs 0..n-1 of each experiment (a run folder shared
    with a point run at more seeds holds more; the score must not depend on what else ran).
    ``scratch``: where the CVT report may write its tables (only when CVT runs are present; a
    temporary folder when None). ``cvt_cache``: CVT verdicts by run folder, shared between the
    points of a study (most points share the default reading's CVT runs). ``summaries_out``, when
    given, receives the Tables 2-5 summaries {(experiment, algorithm, variant): Summary} scored.
    """
    from motorde.analysis.dc_tables import comparisons, performance_tables
    from motorde.analysis.results import load_results

    results_dir = Path(results_dir)
    warnings: list[str] = []
    everything = load_results(results_dir, warnings)
    for name, n in (seeds or {}).items():
        if name in everything:
            exp = everything[name]
            exp.runs = exp.runs[exp.runs["seed"] < n].reset_index(drop=True)
            exp.config = {**exp.config, "seeds": n}
    experiments = {k: v for k, v in everything.items() if v.family == "dc_motor"}
    _, summaries = performance_tables(experiments)
    if summaries_out is not None:
        summaries_out.update(summaries)
    comps = comparisons(experiments, n_boot=N_BOOT)
    rows = claims_mod.evaluate(experiments, summaries, comps)
    verdicts = {r["claim"]: r["verdict"] for r in rows}
    cvt_dirs = tuple(sorted(str(v.dir.resolve()) for v in everything.values() if v.family == "cvt"))
    if cvt_dirs and cvt_cache is not None and cvt_dirs in cvt_cache:
        verdicts.update(cvt_cache[cvt_dirs])
    elif cvt_dirs:
        from motorde.families.cvt import report as cvt_report  # the CVT claims come from its report

        import tempfile

        with tempfile.TemporaryDirectory() as tmp:  # the CVT report writes tables; keep them out of results
            out_dir = Path(scratch) if scratch is not None else Path(tmp)
            out_dir.mkdir(parents=True, exist_ok=True)
            cvt_rows = cvt_report.write_cvt_report(results_dir, out_dir, written=[]) or []
        found = {}
        for claim, ids in CVT_CLAIM_IDS.items():
            hit = next((r for r in cvt_rows if r.get("claim") in ids), None)
            if hit is not None:
                found[claim] = str(hit.get("verdict", claims_mod.NOT_TESTED))
        verdicts.update(found)
        if cvt_cache is not None:
            cvt_cache[cvt_dirs] = found
    out_d1 = None  # D1's statistic: Table II runs that converge (the paper: 2 of 10)
    for exp in everything.values():
        if out_d1 is None and exp.family == "cvt" and "converged" in exp.runs:
            t2 = exp.runs[exp.runs["variant"].astype(str).str.startswith("table_II/")]
            if len(t2):
                out_d1 = float(t2["converged"].map(lambda v: str(v).strip().lower() in ("true", "1", "1.0")).sum())
    t8 = comps.get("table8", [])
    stats = {"C1": _rank_effect(comps.get("table6", [])), "C2": _rank_effect(comps.get("table7", [])),
             "C3": _rank_effect([c for c in t8 if c.against["algorithm"] == "nsga2"]),
             "C4": _rank_effect([c for c in t8 if c.against["algorithm"] == "pso"]),
             "C5": _c5_stat(summaries), "C6": _c6_stat(experiments)}
    if out_d1 is not None:
        stats["D1"] = out_d1
    out = {f"verdict_{c}": v for c, v in verdicts.items()}
    out.update({f"stat_{c}": v for c, v in stats.items()})
    out.update(fidelity_parts(summaries, rows))
    return out


def claims_of(design: pd.DataFrame) -> list[str]:
    return [c[len("verdict_"):] for c in design.columns if c.startswith("verdict_")]


def responses_of(design: pd.DataFrame) -> list[str]:
    """The numeric responses of design.csv the effects are computed on."""
    return [c for c in design.columns if c.startswith(("stat_", "fid_")) or c in ("fit_loss", "exp1_within")]


# --- effects, robustness, the fitted reading ----------------------------------------------------

def main_effects(design: pd.DataFrame, factors: Iterable[str], responses: Iterable[str],
                 phase: str | None = None) -> pd.DataFrame:
    """Per factor and response: mean at +1, mean at -1, effect = difference (NaN responses left out).

    ``design`` holds one coded column per factor (``code_<factor>``, -1/+1) and the responses;
    ``phase`` restricts to the points of one phase (the design's balance holds within a phase).
    """
    d = design if phase is None else design[design["phase"] == phase]
    rows = []
    for f in factors:
        code = d[f"code_{f}"].to_numpy(int)
        for r in responses:
            y = pd.to_numeric(d[r], errors="coerce").to_numpy(float)
            ok = np.isfinite(y)
            hi, lo = y[ok & (code > 0)], y[ok & (code < 0)]
            eff = float(hi.mean() - lo.mean()) if hi.size and lo.size else float("nan")
            rows.append({"phase": phase or "all", "factor": f, "response": r,
                         "mean_low": float(lo.mean()) if lo.size else float("nan"),
                         "mean_high": float(hi.mean()) if hi.size else float("nan"),
                         "effect": eff, "n_low": int(lo.size), "n_high": int(hi.size)})
    return pd.DataFrame(rows, columns=["phase", "factor", "response", "mean_low", "mean_high", "effect",
                                       "n_low", "n_high"])


def rank_factors(effects: pd.DataFrame, design: pd.DataFrame, responses: Iterable[str]) -> list[str]:
    """Factors by importance: the sum over ``responses`` of |effect| / (the response's std over
    the points), so responses on different scales count alike; largest first."""
    score: dict[str, float] = {}
    for r in responses:
        y = pd.to_numeric(design[r], errors="coerce")
        sd = float(y.std(ddof=0)) if y.notna().sum() > 1 else 0.0
        if not np.isfinite(sd) or sd == 0:
            continue
        for rec in effects[effects["response"] == r].itertuples():
            if np.isfinite(rec.effect):
                score[rec.factor] = score.get(rec.factor, 0.0) + abs(rec.effect) / sd
    names = list(dict.fromkeys(effects["factor"]))
    return sorted(names, key=lambda f: (-score.get(f, 0.0), names.index(f)))


def better_levels(effects: pd.DataFrame, response: str = "fit_loss") -> dict[str, int]:
    """Per factor the coded level with the lower mean ``response`` (-1 on a tie or no data)."""
    out = {}
    for rec in effects[effects["response"] == response].itertuples():
        out[rec.factor] = 1 if np.isfinite(rec.effect) and rec.effect < 0 else -1
    return out


def _holds(verdict) -> bool:
    return verdict == claims_mod.REPRODUCED


def _tested(verdict) -> bool:
    return isinstance(verdict, str) and verdict != claims_mod.NOT_TESTED


def claim_block(claim: str) -> str:
    """The block (family) of the factors that can change ``claim``: the CVT claims' or the DC motor's."""
    return "cvt" if claim in CVT_CLAIM_IDS else "dc_motor"


def claim_robustness(design: pd.DataFrame, factors: list[str], labels: dict[str, tuple[str, str]],
                     expected: Iterable[str] = (), blocks: dict[str, list[str]] | None = None) -> pd.DataFrame:
    """Per claim: points tested, points where it holds, and the factors that decide it.

    ``blocks`` (block -> its factors, as the study groups them): a claim is then judged on the
    baseline and the points of its own block only (:func:`claim_block`), by that block's
    factors. The other block's points leave the claim's experiments at their default reading, so
    they are repeats of the baseline, and their factors could only be "shared" by accident.

    A factor decides a claim when two tested points differ in that factor alone and the claim
    holds at one and not at the other (the follow-up full factorial has such pairs for every
    one of its factors). Listed as ``factor=level-where-it-holds (pairs)``. When the design has
    no such pair, the factors whose level is the same at every holding point and whose other
    level never holds are listed, marked "(shared by every holding point)". ``expected`` claims
    without a verdict column (no experiment of the study tests them) get a "not tested" row.
    """
    codes = design[[f"code_{f}" for f in factors]].to_numpy(int)
    rows = []
    present = claims_of(design)
    for claim in present + [c for c in expected if c not in present]:
        if f"verdict_{claim}" not in design:
            rows.append({"claim": claim, "points_tested": 0, "points_holding": 0,
                         "factors_that_decide": "none: no experiment of the study tests it"})
            continue
        rows_c, f_c = np.ones(len(design), bool), list(factors)
        if blocks is not None and "block" in design:
            own = claim_block(claim)
            rows_c = ((design["block"] == own) | (design["phase"] == "baseline")).to_numpy()
            f_c = [f for f in factors if f in blocks.get(own, [])]
        v = design[f"verdict_{claim}"].tolist()
        tested = np.array([_tested(x) for x in v]) & rows_c
        holds = np.array([_holds(x) for x in v]) & rows_c
        n_t, n_h = int(tested.sum()), int(holds.sum())
        if n_t == 0:
            decide = "none: not tested at any point"
        elif n_h == 0:
            decide = "none: holds at no point of the design"
        elif n_h == n_t:
            decide = "none: holds at every point tested"
        else:
            cols = [factors.index(f) for f in f_c]
            decide = _deciders(codes[:, cols], tested, holds, f_c, labels)
        rows.append({"claim": claim, "points_tested": n_t, "points_holding": n_h, "factors_that_decide": decide})
    return pd.DataFrame(rows, columns=["claim", "points_tested", "points_holding", "factors_that_decide"])


def _deciders(codes: np.ndarray, tested: np.ndarray, holds: np.ndarray, factors: list[str],
              labels: dict[str, tuple[str, str]]) -> str:
    idx = np.flatnonzero(tested)
    flips: dict[tuple[int, int], set] = {}
    for a_i, a in enumerate(idx):
        for b in idx[a_i + 1:]:
            diff = np.flatnonzero(codes[a] != codes[b])
            if len(diff) == 1 and holds[a] != holds[b]:
                j = int(diff[0])
                level = codes[a, j] if holds[a] else codes[b, j]
                flips.setdefault((j, int(level)), set()).add((int(a), int(b)))
    if flips:
        items = sorted(flips.items(), key=lambda kv: (-len(kv[1]), kv[0][0]))
        return "; ".join(f"{factors[j]}={labels[factors[j]][int(lv > 0)]} ({len(p)} pair{'s' * (len(p) > 1)})"
                         for (j, lv), p in items)
    shared = []
    for j, f in enumerate(factors):
        lv = set(codes[holds, j].tolist())
        if len(lv) == 1:
            level = lv.pop()
            if not (holds & tested & (codes[:, j] != level)).any() and (tested & (codes[:, j] != level)).any():
                shared.append(f"{f}={labels[f][int(level > 0)]}")
    if not shared:
        return "no single factor: holds at points that differ in every factor's level"
    return "; ".join(shared) + " (shared by every holding point)"


def choose_fit(design: pd.DataFrame) -> pd.Series:
    """The point with the lowest fit_loss (Tables 2-3 only); the earliest on a tie."""
    loss = pd.to_numeric(design["fit_loss"], errors="coerce")
    if loss.notna().sum() == 0:
        raise ValueError("no point has a fit loss")
    return design.loc[loss.idxmin()]


# --- outputs ------------------------------------------------------------------------------------

def summary_markdown(design: pd.DataFrame, effects: pd.DataFrame, robustness: pd.DataFrame,
                     factors: list[str]) -> str:
    """results/readings/summary.md: the best points by fit loss, by Exp 1 count within
    [0.8, 1.25] and by Table 2 Spearman; the largest screening effects; the claim robustness."""
    from motorde.analysis.tables import Table, to_markdown

    def levels(rec) -> str:
        alt = [f"{f}={rec[f]}" for f in factors if int(rec[f"code_{f}"]) > 0]
        return ", ".join(alt) if alt else "(the default reading)"

    lines = ["# Reading study: summary", "", f"{len(design)} design points; definitions in docs/readings.md.", ""]
    cols = ["point", "phase", "seeds", "fit_loss", "exp1_within", "fid_spearman_table2", "fid_log_mean",
            "fid_claims_reproduced"]
    for title, key, asc in (("lowest fit loss (Tables 2-3)", "fit_loss", True),
                            ("most Exp 1 variants within [0.8, 1.25] x Table 2", "exp1_within", False),
                            ("highest Spearman with Table 2's order", "fid_spearman_table2", False)):
        d = design.assign(_k=pd.to_numeric(design[key], errors="coerce")).sort_values(
            "_k", ascending=asc, kind="stable").head(3)
        frame = d[[c for c in cols if c in d]].assign(levels=[levels(r) for _, r in d.iterrows()])
        lines += [f"## Best points: {title}", "", to_markdown(Table("best", "", frame), heading=False), ""]
    scr = effects[effects["phase"] == "screening"]
    if not scr.empty:
        top = scr.assign(_a=scr["effect"].abs()).sort_values("_a", ascending=False, kind="stable")
        top = top.groupby("response", sort=False).head(3)[["response", "factor", "mean_low", "mean_high", "effect"]]
        lines += ["## Largest screening effects (3 per response)", "",
                  to_markdown(Table("effects", "", top.sort_values("response", kind="stable")), heading=False), ""]
    lines += ["## Claim robustness", "", to_markdown(Table("rob", "", robustness), heading=False), ""]
    return "\n".join(lines)


# The one table of the study's responses: a readable name for each, and the responses the
# main-effects figure shows. Those are the ones the study's conclusions rest on: the fit loss (the
# fitted reading is chosen on it), the fidelity log ratio (the report's fidelity headline) and the
# claims' statistics (claim robustness judges each claim on them; D1 for the CVT block). The rest
# (Spearman per table, NDS ratio, counts of claims or of Exp 1 rows within a band) restate these
# and stay in effects.csv.
RESPONSE_NAMES = {
    "fit_loss": "fit loss, Tables 2-3 (lower: closer)",
    "fid_log_mean": "median |log(ours/paper)| of mean |e|",
    "stat_C1": "C1: Exp 1 beats Exp 2 (rank effect)",
    "stat_C2": "C2: Exp 1 beats Exp 3 (rank effect)",
    "stat_C3": "C3: Exp 1 beats NSGA-II (rank effect)",
    "stat_C4": "C4: Exp 1 beats PSO (rank effect)",
    "stat_C5": "C5: current-to-rand/1 best, rand/2/dir worst",
    "stat_C6": "C6: NSGA-II breaks the u bounds, Exp 1 not",
    "stat_D1": "D1: CVT Table II starts that converge",
    "fid_spearman_table2": "Spearman rho of Table 2's variant order",
    "fid_spearman_table3": "Spearman rho of Table 3's variant order",
    "fid_spearman_table4": "Spearman rho of Table 4's variant order",
    "fid_spearman_table5": "Spearman rho of Table 5's order",
    "fid_nds_ratio": "median ours/paper of mean(NDS)",
    "fid_claims_reproduced": "claims C1-C6 reproduced",
    "exp1_within": "Exp 1 variants within [0.8, 1.25] x Table 2",
}
FIGURE_RESPONSES = ("fit_loss", "fid_log_mean", "stat_C1", "stat_C2", "stat_C3", "stat_C4", "stat_C5", "stat_C6",
                    "stat_D1")


def factor_labels(design: pd.DataFrame, factors: Iterable[str]) -> dict[str, str]:
    """'name: default -> alternative' for each factor, its levels read from design.csv (long
    levels shortened)."""
    def short(v) -> str:
        v = str(v)
        return v if len(v) <= 26 else v[:24] + "…"

    out = {}
    for f in factors:
        if f in design and f"code_{f}" in design:
            lo = design.loc[design[f"code_{f}"] < 0, f]
            hi = design.loc[design[f"code_{f}"] > 0, f]
            if len(lo) and len(hi):
                out[f] = f"{f}: {short(lo.iloc[0])} → {short(hi.iloc[0])}"
                continue
        out[f] = f
    return out


def effects_figure(effects: pd.DataFrame, path: Path, phase: str = "screening",
                   responses: list[str] | None = None, labels: dict[str, str] | None = None) -> Path:
    """Main effects of every factor (bars: blue raises the response, red lowers it) on the
    responses that matter (:data:`FIGURE_RESPONSES`, or ``responses``), one panel each, named from
    :data:`RESPONSE_NAMES`; factors named by ``labels`` (:func:`factor_labels`). PNG and PDF."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from motorde.analysis.figures import finish, save

    e = effects[effects["phase"] == phase]
    present = list(dict.fromkeys(e["response"]))
    resp = [r for r in (responses or FIGURE_RESPONSES) if r in present] or present
    factors = list(dict.fromkeys(e["factor"]))
    labels = labels or {}
    ncol = min(3, len(resp))
    nrow = max(1, math.ceil(len(resp) / ncol))
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.4 * ncol + 2.6, 0.21 * len(factors) * nrow + 1.0 * nrow + 0.6),
                             squeeze=False, sharey=True)
    for k, ax in enumerate(axes.flat):
        if k >= len(resp):
            ax.axis("off")
            continue
        sub = e[e["response"] == resp[k]].set_index("factor").reindex(factors)
        vals = sub["effect"].to_numpy(float)
        ax.barh(range(len(factors)), np.nan_to_num(vals), color=["tab:red" if v < 0 else "tab:blue" for v in vals])
        ax.axvline(0, color="k", lw=0.6)
        ax.set_title(RESPONSE_NAMES.get(resp[k], resp[k]), fontsize=8)
        ax.set_yticks(range(len(factors)))
        ax.set_yticklabels([labels.get(f, f) for f in factors], fontsize=6.5)
        ax.invert_yaxis()
        ax.tick_params(axis="x", labelsize=7)
        ax.grid(alpha=0.3, axis="x")
    fig.suptitle(f"Main effects ({phase}): mean at the alternative level minus mean at the default", fontsize=10)
    finish(fig)
    path = Path(path)
    return save(fig, path.parent, path.name)[0]


def comparison_table(paper_fit: Path, default: Path) -> pd.DataFrame:
    """Tables 2-5 mean |e| per row beside the paper under the default and the fitted reading
    (``in fit``: the row was part of the fit), then the fidelity parts and the claim verdicts of
    both readings (``table`` = fidelity / claims)."""
    fit_s: dict = {}
    def_s: dict = {}
    # the scores' own summaries: loading and summarising each folder a second time gave the same
    fit_score = score_point(Path(paper_fit), summaries_out=fit_s)
    def_score = score_point(Path(default), summaries_out=def_s)
    rows = []
    for tname in published.PERFORMANCE_TABLES:
        pub = published.performance_table(tname)
        for row in pub["rows"]:
            key = (pub["experiment"], row.get("algorithm", pub.get("algorithm", "mde")), row["variant"])
            d, f = def_s.get(key), fit_s.get(key)
            dm = d.mean if d is not None and d.n_runs else float("nan")
            fm = f.mean if f is not None and f.n_runs else float("nan")
            rows.append({"table": tname[5:], "row": row["variant"], "paper": row["mean"], "default": dm,
                         "default ratio": dm / row["mean"], "paper_fit": fm, "paper_fit ratio": fm / row["mean"],
                         "in fit": "yes" if tname in ("table2", "table3") else "hold-out"})
    for k in sorted(k for k in fit_score if k.startswith("fid_") or k in ("fit_loss", "exp1_within")):
        rows.append({"table": "fidelity", "row": k, "default": def_score.get(k), "paper_fit": fit_score.get(k),
                     "in fit": "yes" if k in ("fit_loss", "exp1_within", "fid_spearman_table2",
                                              "fid_spearman_table3") else "hold-out"})
    for k in sorted(k for k in fit_score if k.startswith("verdict_")):
        rows.append({"table": "claims", "row": k[len("verdict_"):], "default": def_score.get(k),
                     "paper_fit": fit_score.get(k), "in fit": "hold-out"})
    return pd.DataFrame(rows, columns=["table", "row", "paper", "default", "default ratio", "paper_fit",
                                       "paper_fit ratio", "in fit"])


def has_dc_runs(folder: Path) -> bool:
    return folder.is_dir() and any((folder / e / "runs.csv").is_file() for e in ("exp1", "exp2", "exp3", "exp4"))


def report_sections(results_dir: Path, out_dir: Path, readings_dir: Path | None = None,
                    fit_dir: Path | None = None) -> list:
    """The report's sections of the reading study (``readings_dir``, default
    ``<results_dir>/readings``) and of the fitted reading (``fit_dir``, default
    ``<results_dir>/paper_fit``) against the default reading in ``results_dir``: a list of
    :class:`motorde.analysis.report_doc.Section`, empty when the study's outputs are not there.

    They go into the report document, so REPORT.md and index.html show the same tables. The
    main-effects figure is copied into ``<out_dir>/figures/`` because a report's figures live
    inside its own folder (it is moved and published as one).
    """
    import os
    import shutil

    from motorde.analysis.report_doc import Figure, Section
    from motorde.analysis.tables import Table

    results_dir, out_dir = Path(results_dir), Path(out_dir)
    readings_dir = Path(readings_dir) if readings_dir is not None else results_dir / "readings"
    fit_dir = Path(fit_dir) if fit_dir is not None else results_dir / "paper_fit"
    sections = []
    rob = readings_dir / "claim_robustness.csv"
    if rob.is_file():
        design = readings_dir / "design.csv"
        n = len(pd.read_csv(design)) if design.is_file() else 0
        sec = Section("Reading robustness",
                      # the path from the results folder's parent, as the summary names `results/`: the
                      # same text wherever the report is written (--out), so a fresh clone gives it too
                      [f"{n} design points of the reading study (docs/readings.md; every point in "
                       f"`{Path(os.path.relpath(design.resolve(), results_dir.resolve().parent)).as_posix()}`): "
                       "where each claim holds and which factor decides it."],
                      [Table("reading_robustness", "Claims across the readings of the study", pd.read_csv(rob))])
        effects = readings_dir / "effects.csv"
        if effects.is_file():
            # drawn again from effects.csv (committed): the figure the study wrote is not copied, so the
            # report's names and choice of responses are this module's
            eff = pd.read_csv(effects)
            labels = factor_labels(pd.read_csv(design), eff["factor"].unique()) if design.is_file() else {}
            png = effects_figure(eff, out_dir / "figures" / "readings_main_effects", "screening", labels=labels)
            sec.figures.append(Figure(png, "each factor's main effect in the screening design on the responses "
                                           "the study's conclusions rest on (docs/readings.md)"))
        sections.append(sec)
    if has_dc_runs(fit_dir) and has_dc_runs(results_dir) and fit_dir.resolve() != results_dir.resolve():
        sections.append(Section(
            "Fitted reading against the default and the paper",
            ["The fitted reading (configs/readings/paper_fit.yaml) was chosen on Tables 2-3 only; the rows "
             "marked hold-out were not fitted. The default reading stays the default."],
            [Table("fit_vs_default", "The fitted reading beside the default reading and the paper",
                   comparison_table(fit_dir, results_dir))]))
    return sections
