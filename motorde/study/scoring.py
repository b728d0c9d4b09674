"""Scoring a reading of the papers, and the reading-robustness study's effects (issue 12).

One design point is one results folder holding Exp 1-4 (and optionally the CVT runs). Scoring
it (:func:`score_point`) is the only place that reads its runs; everything after works on the
table of scores (design.csv), so the study's conclusions can be recomputed from the committed
csv alone.

Scores of a point (columns of design.csv; :data:`RESPONSES` says which are fitted, which held
out, and docs/readings.md "Responses" defines each):

  verdict_<claim>   the claims module's verdict (C1-C6; D1 when the point has CVT runs), and the
                    hold-out verdicts of Tables 5-8 (T5: Table 5's order and magnitudes; T6-T8:
                    every row's verdict agrees with the paper's)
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
  hold_*            hold-out responses: Tables 4-5 magnitudes (hold_log_t45), Table 4's order
                    over its nine rows (hold_spearman_t4_all), Table 5's order (hold_t5_order)
                    and cells (hold_t5_loss), and the agreement of Tables 6-8's verdicts with
                    the paper's at its stated levels (hold_t6_agree ... hold_t68_direction).
  fit_loss          what the fitted reading minimises: the mean over the cells of Tables 2 and
                    3 (mean, std, best, worst, mean_nds; rows whose numbers are flagged as
                    damaged left out) of |log(ours/paper)|, each capped at log(100) and a
                    missing or diverged cell counted at the cap.
  exp1_within       Exp 1 variants with mean |e| within [0.8, 1.25] x Table 2.
  exp1_rand2dir_ratio, exp1_rand2dir_rank
                    rand/2/dir's Exp 1 mean |e| over Table 2's, and its rank among the Exp 1
                    variants (1 best; the paper's is 9 of 9): the gap the rand/2/dir readings
                    address (Table 2, so fitted tables).

The effects and the protocol's choices made from these scores are in :mod:`motorde.study.effects`;
the study's report sections and docs/readings.md's results in :mod:`motorde.study.sections`.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from motorde.analysis import claims as claims_mod
from motorde.analysis import fidelity, published

DC_CLAIMS = ("C1", "C2", "C3", "C4", "C5", "C6")
# the CVT start-sensitivity claim; the claims module of the CVT report names it
CVT_CLAIM_IDS = {"D1": ("D1", "cvt_ga_start_sensitivity")}
# the hold-out verdicts of the paper's Tables 5-8 (scored like claims: verdict_T5 ... verdict_T8)
TABLE_VERDICTS = ("T5", "T6", "T7", "T8")
ALL_CLAIMS = DC_CLAIMS + tuple(CVT_CLAIM_IDS) + TABLE_VERDICTS
# The significance level the paper states for each Wilcoxon table (Sec. IV's discussion): 0.001 for
# Tables 6-7; Table 8 at 0.007 against NSGA-II ("with a significance level alpha = 0.007") and at
# 0.10 against PSO (its 77.77 % of wins counts rand/1/exp's p = 0.0803).
PAPER_ALPHA = {("table6", "exp2"): 0.001, ("table7", "exp3"): 0.001, ("table8", "nsga2"): 0.007,
               ("table8", "pso"): 0.10}
# the experiments (study names) each claim or table verdict compares
CLAIM_EXPERIMENTS = {"C1": ("exp1", "exp2"), "C2": ("exp1", "exp3"), "C3": ("exp1", "exp4"), "C4": ("exp1", "exp4"),
                     "C5": ("exp1",), "C6": ("exp1", "exp4"), "T5": ("exp4",), "T6": ("exp1", "exp2"),
                     "T7": ("exp1", "exp3"), "T8": ("exp1", "exp4")}
# the runs each table verdict needs, as claims.NEEDS has them for the claims
TABLE_NEEDS = {"T5": (("exp4", "nsga2"), ("exp4", "pso")), "T6": claims_mod.NEEDS["C1"], "T7": claims_mod.NEEDS["C2"],
               "T8": (("exp1", "mde"), ("exp4", "nsga2"), ("exp4", "pso"))}

# Every numeric response of design.csv with its role in the protocol's terms (docs/readings.md):
#   fit-table  computed from Tables 2-3 (Exp 1 and Exp 2) alone: may be a fit response, never hold-out
#   hold-out   computed from what the fit never sees (Tables 4-8, the claims)
#   mixed      fitted and held-out rows together: reported, used in no choice
#   cvt        the CVT paper's claim D1 (its own block; nothing of it is fitted)
RESPONSES = {
    "fit_loss": "fit-table", "exp1_within": "fit-table", "exp1_rand2dir_ratio": "fit-table",
    "exp1_rand2dir_rank": "fit-table", "fid_spearman_table2": "fit-table",
    "fid_spearman_table3": "fit-table", "fid_nds_ratio": "fit-table",
    "fid_log_mean": "mixed",
    "fid_spearman_table4": "hold-out", "fid_claims_reproduced": "hold-out", "hold_log_t45": "hold-out",
    "hold_spearman_t4_all": "hold-out", "hold_t5_order": "hold-out", "hold_t5_loss": "hold-out",
    "hold_t6_agree": "hold-out", "hold_t7_agree": "hold-out", "hold_t8_agree": "hold-out",
    "hold_t8_pso_agree": "hold-out", "hold_t68_agree": "hold-out", "hold_t68_direction": "hold-out",
    **{f"stat_{c}": "hold-out" for c in DC_CLAIMS}, "stat_D1": "cvt",
    **{f"verdict_{c}": "hold-out" for c in DC_CLAIMS + TABLE_VERDICTS}, "verdict_D1": "cvt",
}
# the experiments the fit-table responses read (Table 2 is Exp 1, Table 3 Exp 2)
FIT_EXPERIMENTS = {"fit_loss": ("exp1", "exp2"), "exp1_within": ("exp1",), "exp1_rand2dir_ratio": ("exp1",),
                   "exp1_rand2dir_rank": ("exp1",), "fid_spearman_table2": ("exp1",),
                   "fid_spearman_table3": ("exp2",), "fid_nds_ratio": ("exp1",)}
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
    # Table 5's two rows never make a rank correlation (fidelity.MIN_ROWS): its order is hold_t5_order
    out: dict[str, float] = {f"fid_spearman_{t}": rho for t, (rho, _) in sc["spearman"].items() if t != "table5"}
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
    r2d = summaries.get(("exp1", "mde", "rand/2/dir"))
    paper = published.performance_row("table2", "rand/2/dir")["mean"]
    ran = r2d is not None and r2d.n_runs > 0 and np.isfinite(r2d.mean)
    out["exp1_rand2dir_ratio"] = float(r2d.mean / paper) if ran else float("nan")
    means = sorted(s.mean for (e, a, _), s in summaries.items()
                   if e == "exp1" and a == "mde" and s.n_runs and np.isfinite(s.mean))
    out["exp1_rand2dir_rank"] = float(1 + means.index(r2d.mean)) if ran else float("nan")
    return out


def _sign(x: float) -> int:
    return 1 if x > 0 else (-1 if x < 0 else 0)


def row_agreement(ours, paper, alpha: float):
    """The agreement of one of our Tables 6-8 rows with the paper's at ``alpha``: True when both
    give the same verdict (the direction of R+ - R- and whether p < alpha), claims.REV when both
    are significant in opposite directions, None when ours is missing or untestable (no outcome
    of its pairs could reach alpha), False otherwise. ``ours``, ``paper``: claims.Rec."""
    from motorde.analysis import statistics

    if ours is None or ours.n == 0 or not np.isfinite(ours.p) or statistics.min_attainable_p(ours.n) >= alpha:
        return None
    p_dir, o_dir = _sign(paper.r_plus - paper.r_minus), _sign(ours.r_plus - ours.r_minus)
    p_sig, o_sig = paper.p < alpha, ours.p < alpha
    if o_dir == p_dir and o_sig == p_sig:
        return True
    if p_sig and o_sig and o_dir == -p_dir:
        return claims_mod.REV
    return False


def table_agreement(comps: dict, experiments: dict) -> dict:
    """Tables 6-8 against the paper's rows at its stated levels (:data:`PAPER_ALPHA`): the
    verdicts verdict_T6 ... verdict_T8 (every row agrees: reproduced) and the responses
    hold_t6_agree ... hold_t8_agree (the fraction of the testable rows that agree),
    hold_t68_agree (rows of the 36 that agree; an untestable row does not), hold_t68_direction
    (rows whose direction is the paper's), hold_t8_pso_agree (the fraction of Table 8's nine PSO
    rows that agree: the paper's pattern, PSO level with rand/1/bin and better than rand/2/dir) and
    n_t68_testable."""
    out: dict = {}
    n_agree = n_dir = n_testable = 0
    for name, tname in (("T6", "table6"), ("T7", "table7"), ("T8", "table8")):
        ours = {(r.variant, r.against): r for r in claims_mod.recs_from_comparisons(comps.get(tname, []))}
        if tname == "table8":
            ours8 = ours
        parts = []
        for pr in claims_mod.recs_from_paper(tname):
            o = ours.get((pr.variant, pr.against))
            part = row_agreement(o, pr, PAPER_ALPHA[(tname, pr.against)])
            parts.append(part)
            if o is not None and o.n > 0 and _sign(o.r_plus - o.r_minus) == _sign(pr.r_plus - pr.r_minus):
                n_dir += 1
        tested = [q for q in parts if q is not None]
        n_testable += len(tested)
        n_agree += sum(q is True for q in tested)
        out[f"hold_{name.lower()}_agree"] = sum(q is True for q in tested) / len(tested) if tested else float("nan")
        out[f"verdict_{name}"] = claims_mod.verdict(
            parts, claims_mod.missing_parts(name, experiments, TABLE_NEEDS[name]),
            untestable="no row testable at the paper's level with these pairs")
    t8 = [(pr, ours8.get((pr.variant, pr.against))) for pr in claims_mod.recs_from_paper("table8") if pr.against == "pso"]
    pso = [row_agreement(o, pr, PAPER_ALPHA[("table8", "pso")]) for pr, o in t8]
    pso = [q for q in pso if q is not None]
    out["hold_t8_pso_agree"] = sum(q is True for q in pso) / len(pso) if pso else float("nan")
    out["hold_t68_agree"] = float(n_agree)
    out["hold_t68_direction"] = float(n_dir)
    out["n_t68_testable"] = float(n_testable)
    return out


def table45_holdout(summaries: dict, experiments: dict) -> dict:
    """Tables 4-5, held out: hold_log_t45 (the median |log(ours/paper)| of mean |e| over the
    eleven rows of Tables 4-5) and hold_spearman_t4_all (Table 4's order over its nine rows): the
    three rows the fidelity score leaves out have a damaged std, best or name (reading note 15),
    not a damaged mean, so both use every row; hold_t5_order (+1 when
    PSO's mean is below NSGA-II's, as in the paper; -1 otherwise), hold_t5_loss (the fit loss's
    cell measure over Table 5's cells) and verdict_T5 (parts: the order, and each mean within
    [0.8, 1.25] x the paper's)."""
    out: dict = {}
    logs, t4 = [], []
    for tname in ("table4", "table5"):
        pub = published.performance_table(tname)
        for row in pub["rows"]:
            s = summaries.get((pub["experiment"], row.get("algorithm", pub.get("algorithm", "mde")), row["variant"]))
            m = s.mean if s is not None and s.n_runs else float("nan")
            usable = np.isfinite(m) and m > 0 and isinstance(row.get("mean"), (int, float)) and row["mean"] > 0
            if usable:
                logs.append(abs(math.log(m / row["mean"])))
            if usable and tname == "table4":
                t4.append((m, row["mean"]))
    out["hold_log_t45"] = float(np.median(logs)) if len(logs) >= fidelity.MIN_ROWS else float("nan")
    out["hold_spearman_t4_all"] = fidelity.spearman([a for a, _ in t4], [b for _, b in t4]) \
        if len(t4) >= fidelity.MIN_ROWS else float("nan")
    pub = published.performance_table("table5")
    cells, means = [], {}
    for row in pub["rows"]:
        alg = row.get("algorithm", pub.get("algorithm"))
        s = summaries.get((pub["experiment"], alg, row["variant"]))
        ran = s is not None and s.n_runs > 0
        means[row["variant"]] = (s.mean if ran else float("nan"), row["mean"])
        for col in FIT_COLUMNS:
            if row.get(col) is not None:
                cells.append(_abslog(getattr(s, col) if ran else float("nan"), row[col]))
    out["hold_t5_loss"] = float(np.mean(cells)) if cells else float("nan")
    (n_ours, _), (p_ours, _) = means["nsga2"], means["pso"]
    order_known = np.isfinite(n_ours) and np.isfinite(p_ours)
    out["hold_t5_order"] = (1.0 if p_ours < n_ours else -1.0) if order_known else float("nan")
    parts = [(p_ours < n_ours) if order_known else None] + \
        [(WITHIN[0] <= o / q <= WITHIN[1]) if np.isfinite(o) else None for o, q in means.values()]
    out["verdict_T5"] = claims_mod.verdict(parts, claims_mod.missing_parts("T5", experiments, TABLE_NEEDS["T5"]))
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
    out.update(table45_holdout(summaries, experiments))
    out.update(table_agreement(comps, experiments))
    return out
