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

Main effect of a factor on a response: mean over the points at its +1 level minus the mean at
its -1 level (a balanced two-level design makes this the least-squares main effect); a factor
of more levels has one effect per level other than the default, against the default.

The protocol (the study file's ``protocol``; docs/readings.md "The protocol") decides what ranks
the follow-up factors (:func:`followup_plan`) and which point is the fitted reading
(:func:`choose_fit`): the fit responses only, so that no hold-out response enters any choice
(tests/study/test_readings_effects.py permutes them and finds the same choices).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable

import numpy as np
import pandas as pd

from motorde.analysis import claims as claims_mod
from motorde.analysis import fidelity, published
from motorde.study.design import level_index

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


def claims_of(design: pd.DataFrame) -> list[str]:
    return [c[len("verdict_"):] for c in design.columns if c.startswith("verdict_")]


def responses_of(design: pd.DataFrame) -> list[str]:
    """The numeric responses of design.csv the effects are computed on."""
    return [c for c in design.columns if c.startswith(("stat_", "fid_", "hold_", "exp1_")) or c == "fit_loss"]


# --- the protocol ---------------------------------------------------------------------------------

def block_experiments(study) -> dict[str, set[str]]:
    """{block: the experiments its factors change} of a study (motorde.study.design.Study)."""
    out: dict[str, set[str]] = {}
    for f in study.factors:
        out.setdefault(f.block, set()).update(f.experiments)
    return out


def fitted_blocks(study) -> list[str]:
    """The blocks whose factors change an experiment a fit response reads: their points are the
    fitted reading's candidates and their follow-ups are ranked on the fit responses."""
    fit_exps = {e for r in study.protocol["fit"] for e in FIT_EXPERIMENTS.get(r, ())}
    return [b for b, exps in block_experiments(study).items() if exps & fit_exps]


def check_protocol(study) -> list[str]:
    """Check the study's protocol against the responses this module computes (raises ConfigError
    naming the field); returns the fitted blocks (:func:`fitted_blocks`).

    A fit response is computed from Tables 2-3 alone and fit_loss is one of them (it chooses the
    fitted reading and the better levels); a hold-out response is never computed from them, nor a
    mix (fid_log_mean); a block whose factors change no experiment of the fit is exploratory and
    names the numeric responses that rank its follow-up; a fitted block cannot be exploratory.
    """
    from motorde.core.errors import ConfigError

    pr = study.protocol
    known = sorted(RESPONSES)
    for where in ("fit", "holdout", "nearly_implied"):
        for r in pr[where]:
            if r not in RESPONSES:
                raise ConfigError(f"protocol.{where}", r, "responses of design.csv: " + ", ".join(known))
    fit_table = [r for r, role in RESPONSES.items() if role == "fit-table"]
    for r in pr["fit"]:
        if RESPONSES[r] != "fit-table":
            raise ConfigError("protocol.fit", r, "responses computed from Tables 2-3 alone: " + ", ".join(fit_table))
    if "fit_loss" not in pr["fit"]:
        raise ConfigError("protocol.fit", pr["fit"], "a list with fit_loss (the loss the fitted reading minimises)")
    for r in pr["holdout"]:
        if RESPONSES[r] != "hold-out":
            raise ConfigError("protocol.holdout", r, "responses the fit never sees (not " + RESPONSES[r] + "): "
                              + ", ".join(k for k, v in RESPONSES.items() if v == "hold-out"))
    fitted = fitted_blocks(study)
    present = block_experiments(study)
    numeric = [r for r in RESPONSES if not r.startswith("verdict_")]
    for b, names in pr["exploratory"].items():
        if b not in present:
            continue  # a block this study has no factor of (a reduced copy of the study file)
        if b in fitted:
            raise ConfigError(f"protocol.exploratory.{b}", names, "no entry: the block changes an experiment of the "
                              "fit (" + ", ".join(sorted(present[b])) + "), so the fit responses rank its follow-up")
        for r in names:
            if r not in numeric:
                raise ConfigError(f"protocol.exploratory.{b}", r, "numeric responses: " + ", ".join(numeric))
    for b in present:
        if b not in fitted and b not in pr["exploratory"]:
            raise ConfigError("protocol.exploratory", f"(no entry for block {b})", f"the responses that rank block "
                              f"{b}'s follow-up: its factors change no experiment of the fit, so the fit "
                              "responses cannot rank them")
    return fitted


def response_role(name: str, protocol: dict | None) -> str:
    """A response's role for the fit-versus-default table: fit, hold-out (nearly implied by the
    fit), hold-out, or what it is when the protocol lists it nowhere (fit-table: computed from
    the fitted tables; mixed)."""
    if protocol is not None:
        if name in protocol["fit"]:
            return "fit"
        if name in protocol.get("nearly_implied", []):
            return "hold-out, nearly implied by the fit"
        if name in protocol["holdout"]:
            return "hold-out"
    role = RESPONSES.get(name, "")
    if role == "fit-table":
        return "fit" if protocol is None and name == "fit_loss" else "fitted tables (not in the choice)"
    return {"mixed": "mixed: fitted and hold-out rows (not in the choice)"}.get(role, role or "not classified")


# --- effects, robustness, the fitted reading ----------------------------------------------------

def main_effects(design: pd.DataFrame, factors: Iterable[str], responses: Iterable[str],
                 phase: str | None = None) -> pd.DataFrame:
    """Per factor and response: mean at +1, mean at -1, effect = difference (NaN responses left out).

    ``design`` holds one coded column per factor (``code_<factor>``, -1/+1; a factor of more
    levels codes level j >= 1 as j, and gets one row per such level, each against the default)
    and the responses; ``phase`` restricts to the points of one phase (the design's balance
    holds within a phase). ``level``: the label of the level compared with the default (the
    factor's own column of ``design`` when it has one), ``code``: its code.
    """
    d = design if phase is None else design[design["phase"] == phase]
    rows = []
    for f in factors:
        code = d[f"code_{f}"].to_numpy(int)
        highs = sorted(set(code[code > 0].tolist())) or [1]
        for j in highs:
            at = d.loc[code == j, f] if f in d else None
            label = str(at.iloc[0]) if at is not None and len(at) else str(j)
            for r in responses:
                y = pd.to_numeric(d[r], errors="coerce").to_numpy(float)
                ok = np.isfinite(y)
                hi, lo = y[ok & (code == j)], y[ok & (code < 0)]
                eff = float(hi.mean() - lo.mean()) if hi.size and lo.size else float("nan")
                rows.append({"phase": phase or "all", "factor": f, "level": label, "code": j, "response": r,
                             "mean_low": float(lo.mean()) if lo.size else float("nan"),
                             "mean_high": float(hi.mean()) if hi.size else float("nan"),
                             "effect": eff, "n_low": int(lo.size), "n_high": int(hi.size)})
    return pd.DataFrame(rows, columns=EFFECT_COLUMNS)


EFFECT_COLUMNS = ["phase", "factor", "level", "code", "response", "mean_low", "mean_high", "effect", "n_low", "n_high"]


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
    """Per factor the coded level with the lowest mean ``response``: a level other than the
    default only when its effect is negative (the most negative of a factor of more levels, the
    first listed on a tie); -1 on a tie with the default or without data (protocol.ties.level)."""
    out: dict[str, int] = {}
    best: dict[str, float] = {}
    for rec in effects[effects["response"] == response].itertuples():
        code = int(getattr(rec, "code", 1))
        out.setdefault(rec.factor, -1)
        if np.isfinite(rec.effect) and rec.effect < best.get(rec.factor, 0.0):
            out[rec.factor], best[rec.factor] = code, float(rec.effect)
    return out


def followup_plan(design: pd.DataFrame, effects: pd.DataFrame, groups: dict[str, list[str]], protocol: dict,
                  fitted: list[str], k: int, others: str = "best") -> tuple[dict[str, list[str]], dict[str, dict]]:
    """The follow-up of every block from the screening (docs/readings.md, "The protocol").

    Returns ({block: its follow-up factors}, {block: the codes of every factor the block's
    follow-up fixes}). A fitted block's factors are ranked by :func:`rank_factors` on the fit
    responses only (protocol["fit"]); an exploratory block's on protocol["exploratory"][block]
    (its factors change no fit response, so this cannot reach the fit). Ties go to the factor
    listed first in the study. With ``others`` "best", a fitted block's follow-up fixes every
    other factor of every fitted block at its lower-fit-loss level (:func:`better_levels`); an
    exploratory block's, and "default", leave them at their defaults. No hold-out response is
    read: permuting them leaves the plan as it is (tests/study/test_readings_effects.py).
    """
    responses = responses_of(design)
    tops: dict[str, list[str]] = {}
    for b, names in groups.items():
        scr = design[(design["phase"] == "screening") & (design["block"] == b)]
        rank_by = protocol["fit"] if b in fitted else protocol["exploratory"].get(b, [])
        e_b = effects[effects["factor"].isin(names)]
        tops[b] = rank_factors(e_b, scr, [r for r in rank_by if r in responses])[:k]
    best: dict[str, int] = {}
    if others == "best":
        for b in fitted:
            best.update(better_levels(effects[effects["factor"].isin(groups[b])]))
    fixed = {b: (dict(best) if b in fitted else {}) for b in groups}
    return tops, fixed


def _holds(verdict) -> bool:
    return verdict == claims_mod.REPRODUCED


def _tested(verdict) -> bool:
    return claims_mod.is_tested(verdict)


def claim_block(claim: str) -> str:
    """The block (family) of the factors that can change ``claim``: the CVT claims' or the DC motor's."""
    return "cvt" if claim in CVT_CLAIM_IDS else "dc_motor"


def claim_blocks(claim: str, block_exps: dict[str, set[str]]) -> list[str]:
    """The blocks whose factors change an experiment ``claim`` compares (:data:`CLAIM_EXPERIMENTS`);
    D1's is the CVT block."""
    if claim in CVT_CLAIM_IDS:
        return ["cvt"]
    needs = set(CLAIM_EXPERIMENTS.get(claim, ()))
    return [b for b, exps in block_exps.items() if exps & needs]


def claim_robustness(design: pd.DataFrame, factors: list[str], labels: dict[str, tuple[str, ...]],
                     expected: Iterable[str] = (), blocks: dict[str, list[str]] | None = None,
                     block_exps: dict[str, set[str]] | None = None) -> pd.DataFrame:
    """Per claim: points tested, points where it holds, and the factors that decide it.

    ``blocks`` (block -> its factors, as the study groups them): a claim is then judged on the
    baseline and the points of its own blocks only, by those blocks' factors: with
    ``block_exps`` (block -> the experiments its factors change) the blocks that change an
    experiment the claim compares (:func:`claim_blocks`), else the block of its family
    (:func:`claim_block`). Another block's points leave the claim's experiments at their default
    reading, so they are repeats of the baseline, and their factors could only be "shared" by
    accident.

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
            own = claim_blocks(claim, block_exps) if block_exps is not None else [claim_block(claim)]
            rows_c = (design["block"].isin(own) | (design["phase"] == "baseline")).to_numpy()
            f_c = [f for f in factors if any(f in blocks.get(b, []) for b in own)]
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
        return "; ".join(f"{factors[j]}={labels[factors[j]][level_index(lv)]} ({len(p)} pair{'s' * (len(p) > 1)})"
                         for (j, lv), p in items)
    shared = []
    for j, f in enumerate(factors):
        lv = set(codes[holds, j].tolist())
        if len(lv) == 1:
            level = lv.pop()
            if not (holds & tested & (codes[:, j] != level)).any() and (tested & (codes[:, j] != level)).any():
                shared.append(f"{f}={labels[f][level_index(level)]}")
    if not shared:
        return "no single factor: holds at points that differ in every factor's level"
    return "; ".join(shared) + " (shared by every holding point)"


def choose_fit(design: pd.DataFrame, fitted: Iterable[str] | None = None) -> pd.Series:
    """The point with the lowest fit_loss (Tables 2-3 only) among the baseline and the points of
    the ``fitted`` blocks (every point when None); the earliest in design order on a tie
    (protocol.ties.fit)."""
    d = design if fitted is None or "block" not in design else \
        design[(design["phase"] == "baseline") | design["block"].isin(list(fitted))]
    loss = pd.to_numeric(d["fit_loss"], errors="coerce")
    if loss.notna().sum() == 0:
        raise ValueError("no point has a fit loss")
    return d.loc[loss.idxmin()]


# --- outputs ------------------------------------------------------------------------------------

def summary_markdown(design: pd.DataFrame, effects: pd.DataFrame, robustness: pd.DataFrame,
                     factors: list[str]) -> str:
    """results/readings/summary.md: the best points by fit loss, by Exp 1 count within
    [0.8, 1.25] and by Table 2 Spearman; the largest screening effects; the claim robustness."""
    from motorde.analysis.tables import Table, to_markdown

    def levels(rec) -> str:
        alt = [f"{f}={rec[f]}" for f in factors if f"code_{f}" in rec and int(rec[f"code_{f}"]) > 0]
        return ", ".join(alt) if alt else "(the default reading)"

    proto = f" Protocol {design['protocol'].iloc[0]} (the `protocol` column)." if "protocol" in design and len(design) \
        else ""
    lines = ["# Reading study: summary", "", f"{len(design)} design points; definitions in docs/readings.md.{proto}", ""]
    cols = ["point", "phase", "block", "seeds", "fit_loss", "exp1_within", "fid_spearman_table2", "hold_log_t45",
            "hold_t5_order", "hold_t8_pso_agree", "hold_t68_agree"]
    rankings = (("lowest fit loss (Tables 2-3; the fit)", "fit_loss", True),
                ("most Exp 1 variants within [0.8, 1.25] x Table 2", "exp1_within", False),
                ("highest Spearman with Table 2's order", "fid_spearman_table2", False),
                ("hold-out, reported only: most Tables 6-8 rows agreeing with the paper", "hold_t68_agree", False),
                ("hold-out, reported only: Table 8's PSO rows agreeing with the paper", "hold_t8_pso_agree", False),
                ("hold-out, reported only: Table 5's cells (lowest loss)", "hold_t5_loss", True))
    for title, key, asc in rankings:
        if key not in design:
            continue
        d = design.assign(_k=pd.to_numeric(design[key], errors="coerce")).sort_values(
            "_k", ascending=asc, kind="stable", na_position="last").head(3)
        frame = d[[c for c in cols if c in d]].assign(levels=[levels(r) for _, r in d.iterrows()])
        lines += [f"## Best points: {title}", "", to_markdown(Table("best", "", frame), heading=False), ""]
    if "hold_t5_order" in design:
        t5 = design[pd.to_numeric(design["hold_t5_order"], errors="coerce") > 0]
        lines += ["## Points with Table 5's order (PSO below NSGA-II)", ""]
        lines += ([to_markdown(Table("t5", "", t5[[c for c in cols if c in t5]].assign(
            levels=[levels(r) for _, r in t5.iterrows()])), heading=False)] if len(t5) else ["none"]) + [""]
    scr = effects[effects["phase"] == "screening"]
    if not scr.empty:
        top = scr.assign(_a=scr["effect"].abs()).sort_values("_a", ascending=False, kind="stable")
        top = top.groupby("response", sort=False).head(3)[
            [c for c in ("response", "factor", "level", "mean_low", "mean_high", "effect") if c in scr]]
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
    "exp1_rand2dir_ratio": "rand/2/dir's mean |e|, ours over Table 2's",
    "exp1_rand2dir_rank": "rand/2/dir's rank among the Exp 1 variants",
    "hold_spearman_t4_all": "Spearman rho of Table 4's order, all 9 rows",
    "hold_log_t45": "median |log(ours/paper)|, Tables 4-5",
    "hold_t5_order": "Table 5: PSO below NSGA-II (+1) or not (-1)",
    "hold_t5_loss": "Table 5's cells, the fit loss's measure",
    "hold_t68_agree": "Tables 6-8 rows agreeing with the paper",
    "hold_t8_pso_agree": "Table 8's PSO rows agreeing with the paper",
}
FIGURE_RESPONSES = ("fit_loss", "fid_log_mean", "stat_C1", "stat_C2", "stat_C3", "stat_C4", "stat_C5", "stat_C6",
                    "stat_D1")
# under a protocol: after its fit and exploratory responses, the main hold-out ones (a panel per
# response of design.csv would make a figure metres tall; effects.csv has every response)
FIGURE_HOLDOUT = ("hold_log_t45", "hold_spearman_t4_all", "hold_t68_agree", "stat_C1", "stat_C2", "stat_C5")


def figure_responses(protocol: dict | None) -> list[str]:
    """The main-effects figure's panels: the protocol's fit and exploratory responses, then
    :data:`FIGURE_HOLDOUT`; without a protocol (outputs from before it), :data:`FIGURE_RESPONSES`."""
    if not protocol:
        return list(FIGURE_RESPONSES)
    return list(dict.fromkeys(list(protocol.get("fit", [])) + [r for rs in protocol.get("exploratory", {}).values()
                                                                for r in rs] + list(FIGURE_HOLDOUT)))


def factor_labels(design: pd.DataFrame, factors: Iterable[str]) -> dict[str, str]:
    """'name: default -> alternative' for each factor, its levels read from design.csv (long
    levels shortened); for a factor of more levels one entry per alternative level, keyed
    'name=level' as effects_figure names its bars."""
    def short(v) -> str:
        v = str(v)
        return v if len(v) <= 26 else v[:24] + "…"

    out = {}
    for f in factors:
        if f in design and f"code_{f}" in design:
            lo = design.loc[design[f"code_{f}"] < 0, f]
            hi = design.loc[design[f"code_{f}"] > 0, f]
            if len(lo) and design[f"code_{f}"].max() > 1:  # a bar per level, named factor=level (effects_figure)
                for v in dict.fromkeys(hi.astype(str)):
                    out[f"{f}={v}"] = f"{f}: {short(lo.iloc[0])} → {short(v)}"
                continue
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
    if "level" in e:  # a factor of more levels has a bar per level: name them factor=level
        many = e.groupby("factor")["code"].transform("max") > 1 if "code" in e else False
        e = e.assign(factor=np.where(many, e["factor"] + "=" + e["level"].astype(str), e["factor"]))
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


ROLE_ORDER = ("fit", "fitted tables (not in the choice)", "hold-out, nearly implied by the fit", "hold-out",
              "mixed: fitted and hold-out rows (not in the choice)")


def load_protocol(readings_dir: Path | None) -> dict | None:
    """The protocol the study wrote (``protocol.json`` beside design.csv), or None."""
    from motorde.core.errors import UserError
    from motorde.core.loading import is_regular_file, load_json_file

    path = None if readings_dir is None else Path(readings_dir) / "protocol.json"
    if path is None or not is_regular_file(path):
        return None
    try:
        doc = load_json_file(path, "table")
    except UserError:  # too large, too deep, not JSON: no protocol, as if absent
        return None
    return doc.get("protocol") if isinstance(doc, dict) and isinstance(doc.get("protocol"), dict) else None


def comparison_table(paper_fit: Path, default: Path, protocol: dict | None = None) -> pd.DataFrame:
    """Tables 2-5 mean |e| per row beside the paper under the default and the fitted reading,
    then every response and verdict of both readings (``table`` = response / verdict), each with
    its ``role`` in the protocol (:func:`response_role`): the Tables 2-3 rows and the fit
    responses are "fit"; the rows are grouped by role, fitted first, so the hold-out stands apart."""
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
                         "role": "fit" if tname in ("table2", "table3") else "hold-out"})
    for k in sorted(k for k in fit_score if k in RESPONSES and not k.startswith("verdict_")):
        rows.append({"table": "response", "row": k, "default": def_score.get(k), "paper_fit": fit_score.get(k),
                     "role": response_role(k, protocol)})
    for k in sorted(k for k in fit_score if k.startswith("verdict_")):
        rows.append({"table": "verdict", "row": k[len("verdict_"):], "default": def_score.get(k),
                     "paper_fit": fit_score.get(k), "role": response_role(k, protocol)})
    frame = pd.DataFrame(rows, columns=["table", "row", "paper", "default", "default ratio", "paper_fit",
                                        "paper_fit ratio", "role"])
    rank = {r: i for i, r in enumerate(ROLE_ORDER)}
    return frame.iloc[sorted(range(len(frame)), key=lambda i: (rank.get(frame["role"].iat[i], len(rank)), i))] \
        .reset_index(drop=True)


def has_dc_runs(folder: Path) -> bool:
    return folder.is_dir() and any((folder / e / "runs.csv").is_file() for e in ("exp1", "exp2", "exp3", "exp4"))


def report_sections(results_dir: Path, out_dir: Path, readings_dir: Path | None = None,
                    fit_dir: Path | None = None) -> list:
    """The report's sections of the reading study (``readings_dir``, default
    ``<results_dir>/readings``) and of the fitted reading (``fit_dir``, default
    ``<results_dir>/paper_fit``) against the default reading in ``results_dir``: a list of
    :class:`motorde.analysis.report_doc.Section`, empty when the study's outputs are not there.

    They go into the report document, so REPORT.md and index.html show the same tables. The
    main-effects figure is drawn from effects.csv into ``<out_dir>/figures/`` because a report's
    figures live inside its own folder (it is moved and published as one).
    """
    import os

    from motorde.analysis.report_doc import Figure, Section
    from motorde.analysis.tables import Table
    from motorde.core.loading import bytes_io

    results_dir, out_dir = Path(results_dir), Path(out_dir)
    readings_dir = Path(readings_dir) if readings_dir is not None else results_dir / "readings"
    fit_dir = Path(fit_dir) if fit_dir is not None else results_dir / "paper_fit"
    sections = []
    rob = readings_dir / "claim_robustness.csv"
    if rob.is_file():
        design = readings_dir / "design.csv"
        n = len(pd.read_csv(bytes_io(design, "table"))) if design.is_file() else 0
        sec = Section("Reading robustness",
                      # the path from the results folder's parent, as the summary names `results/`: the
                      # same text wherever the report is written (--out), so a fresh clone gives it too
                      [f"{n} design points of the reading study (docs/readings.md; every point in "
                       f"`{Path(os.path.relpath(design.resolve(), results_dir.resolve().parent)).as_posix()}`): "
                       "where each claim holds and which factor decides it."],
                      [Table("reading_robustness", "Claims across the readings of the study",
                             pd.read_csv(bytes_io(rob, "table")))])
        effects = readings_dir / "effects.csv"
        if effects.is_file():
            # drawn again from effects.csv (committed): the figure the study wrote is not copied, so the
            # report's names and choice of responses are this module's
            eff = pd.read_csv(bytes_io(effects, "table"))
            labels = (factor_labels(pd.read_csv(bytes_io(design, "table")), eff["factor"].unique())
                      if design.is_file() else {})
            png = effects_figure(eff, out_dir / "figures" / "readings_main_effects", "screening",
                                 figure_responses(load_protocol(readings_dir)), labels=labels)
            sec.figures.append(Figure(png, "each factor's main effect in the screening design on the responses "
                                           "the study's conclusions rest on (docs/readings.md)"))
        sections.append(sec)
    if has_dc_runs(fit_dir) and has_dc_runs(results_dir) and fit_dir.resolve() != results_dir.resolve():
        sections.append(Section(
            "Fitted reading against the default and the paper",
            ["The fitted reading (configs/readings/paper_fit.yaml) was chosen on the fit responses only "
             "(Tables 2-3, the study's protocol); the rows whose role is hold-out entered no choice of the "
             "study. The default reading stays the default."],
            [Table("fit_vs_default", "The fitted reading beside the default reading and the paper",
                   comparison_table(fit_dir, results_dir, load_protocol(readings_dir)))]))
    return sections


# --- docs/readings.md's results, from the files ---------------------------------------------------

DOC_BEGIN = ("<!-- results: generated by scripts/readings_doc.py from results/readings/ and "
             "results/paper_fit/report/; do not edit by hand -->")
DOC_END = "<!-- end of the generated results -->"


def _number(v):
    """A cell read back from a csv column that mixes numbers and words: a float when it is one."""
    if isinstance(v, str):
        try:
            return float(v)
        except ValueError:
            return v
    return v


def _md(frame: pd.DataFrame, digits: int = 3) -> str:
    from motorde.analysis.tables import Table, to_markdown

    frame = frame.reset_index(drop=True).astype(object).apply(lambda col: col.map(_number))
    return to_markdown(Table("doc", "", frame, digits=digits), heading=False).rstrip("\n")


def _levels_of(rec, factors: list[str]) -> str:
    alt = [f"{f}={rec[f]}" for f in factors if f"code_{f}" in rec and int(rec[f"code_{f}"]) > 0]
    return ", ".join(alt) if alt else "(the default reading)"


def results_markdown(readings_dir: Path, fit_report: Path | None = None) -> str:
    """The results section of docs/readings.md, every number read from the study's outputs
    (design.csv, effects.csv, claim_robustness.csv, protocol.json; fit_vs_default.csv of the fit's
    report), so the document cannot drift from them (tests/study/test_readings_report_sections.py).
    Outputs made before the protocol (no protocol.json) give a note that they are to be regenerated."""
    import json

    readings_dir = Path(readings_dir)
    proto_path = readings_dir / "protocol.json"
    if not (readings_dir / "design.csv").is_file() or not proto_path.is_file():
        return ("The committed `results/readings/` were made before the study had its protocol (no "
                "`protocol.json`), so none of their numbers is quoted here. `make readings` runs the study under "
                "the protocol above and fills this section from its outputs.")
    proto = json.loads(proto_path.read_text(encoding="utf-8"))
    design = pd.read_csv(readings_dir / "design.csv")
    effects = pd.read_csv(readings_dir / "effects.csv")
    rob = pd.read_csv(readings_dir / "claim_robustness.csv")
    factors = [c[len("code_"):] for c in design.columns if c.startswith("code_")]
    fitted = list(proto.get("fitted_blocks", []))
    out = []
    counts = design.groupby(["phase", "block"], dropna=False, sort=False).size()
    parts = [f"{ph} {'' if pd.isna(b) or b == '' else b + ' '}{n}" for (ph, b), n in counts.items()]
    out += [f"Protocol `{proto['hash']}` ({', '.join(fitted)} fitted; every other block exploratory). "
            f"{len(design)} design points: " + "; ".join(parts) + ".", ""]

    fol = effects[effects["phase"] == "followup"]
    if len(fol):
        rows = []
        for b in dict.fromkeys(design.loc[design["phase"] == "followup", "block"]):
            names = [f for f in dict.fromkeys(fol["factor"]) if f in factors and
                     (design.loc[design["block"] == b, f"code_{f}"] != -1).any() and
                     (design.loc[(design["phase"] == "followup") & (design["block"] == b), f"code_{f}"].nunique() > 1)]
            rank_by = ", ".join(proto["protocol"]["fit"]) if b in fitted else \
                ", ".join(proto["protocol"]["exploratory"].get(b, []))
            rows.append({"block": b, "ranked on": rank_by, "follow-up factors": ", ".join(names)})
        out += ["**The follow-up factors** (`effects.csv`, phase followup)", "", _md(pd.DataFrame(rows)), ""]

    scr = effects[(effects["phase"] == "screening") & (effects["response"] == "fit_loss")]
    scr = scr[scr["factor"].isin([f for f in factors if design.loc[design["block"].isin(fitted), f"code_{f}"].ne(-1)
                                  .any()])]
    if len(scr):
        top = scr.assign(_a=scr["effect"].abs()).sort_values("_a", ascending=False, kind="stable").head(8)
        out += ["**The largest screening effects on the fit loss** (alternative level minus default; "
                "negative: closer to Tables 2-3)", "",
                _md(top[["factor", "level", "mean_low", "mean_high", "effect"]]), ""]

    r2d = design[(design["block"] == "rand2dir") & (design["phase"] == "screening")]
    if len(r2d) and "dir_order" in design:
        cols = [c for c in ("dir_order", "exp1_rand2dir_ratio", "exp1_rand2dir_rank", "fit_loss",
                            "fid_spearman_table2", "fid_spearman_table3") if c in r2d]
        out += ["**rand/2/dir's readings** (block rand2dir, screening; the paper's rand/2/dir is last of 9 in "
                "Table 2)", "", _md(r2d[cols]), ""]

    e4 = effects[(effects["phase"] == "screening") & effects["factor"].isin(
        [f for f in factors if (design.loc[design["block"] == "exp4", f"code_{f}"] != -1).any()])]
    if len(e4):
        resp = [r for r in proto["protocol"]["exploratory"].get("exp4", []) if r in set(e4["response"])]
        sub = e4[e4["response"].isin(resp)]
        tab = pd.DataFrame({"factor": list(dict.fromkeys(sub["factor"]))})
        for r in resp:  # one column per exploratory response (a response never computed stays a column of dashes)
            tab[r] = tab["factor"].map(sub[sub["response"] == r].set_index("factor")["effect"])
        out += ["**Exp 4's readings** (block exp4, screening effects: alternative level minus default; "
                "exploratory, reported only)", "", _md(tab), ""]
        order = pd.to_numeric(design.get("hold_t5_order"), errors="coerce")
        mine = design["block"] == "exp4"
        t5 = design[mine & (order > 0)]
        others = design[~mine & (order > 0)]
        cols = [c for c in ("point", "phase", "hold_t5_order", "hold_t5_loss", "hold_t8_pso_agree", "stat_C3",
                            "stat_C4") if c in design]
        out += [f"Exp 4 block points with Table 5's order (PSO below NSGA-II): {len(t5)} of {int(mine.sum())}"
                + (":" if len(t5) else "."), ""]
        if len(t5):
            out += [_md(t5[cols].assign(levels=[_levels_of(r, factors) for _, r in t5.iterrows()])), ""]
        out += [f"Points of the other blocks with Table 5's order: {len(others)} of {int((~mine).sum())}"
                + (" (" + ", ".join(others["point"]) + ")." if len(others) else "."), ""]
        t8 = pd.to_numeric(design.get("hold_t8_pso_agree"), errors="coerce")
        if t8.notna().any():
            d8 = design.assign(_k=t8).sort_values("_k", ascending=False, kind="stable", na_position="last").head(3)
            out += ["Most of Table 8's PSO rows agreeing with the paper: " + "; ".join(
                f"{r['point']} {r['_k']:.2f} ({_levels_of(r, factors)})" for _, r in d8.iterrows()) + ".", ""]

    out += ["**Claim robustness** (`claim_robustness.csv`)", "", _md(rob), ""]

    fvd = None if fit_report is None else Path(fit_report) / "fit_vs_default.csv"
    if fvd is not None and fvd.is_file():
        loss = pd.to_numeric(design["fit_loss"], errors="coerce")
        cand = design[(design["phase"] == "baseline") | design["block"].isin(fitted)]
        best = cand.loc[pd.to_numeric(cand["fit_loss"], errors="coerce").idxmin()] if loss.notna().any() else None
        if best is not None:
            out += [f"**The fitted reading** is point {best['point']} ({best['phase']}, fit loss "
                    f"{float(best['fit_loss']):.3f}): {_levels_of(best, factors)}. Beside the default and the paper "
                    "(`fit_vs_default.csv`), the fitted rows first; no hold-out row entered a choice:", ""]
        cmp_ = pd.read_csv(fvd)
        out += [_md(cmp_), ""]
    return "\n".join(out).rstrip("\n")


def fill_doc(doc: Path, text: str) -> bool:
    """Put ``text`` between the markers of ``doc`` (:data:`DOC_BEGIN`, :data:`DOC_END`); True when
    the file changed. Raises ValueError when the markers are missing."""
    doc = Path(doc)
    old = doc.read_text(encoding="utf-8")
    a, b = old.find(DOC_BEGIN), old.find(DOC_END)
    if a < 0 or b < a:
        raise ValueError(f"{doc}: the results markers are missing ({DOC_BEGIN} ... {DOC_END})")
    new = old[:a + len(DOC_BEGIN)] + "\n" + text + "\n" + old[b:]
    if new != old:
        doc.write_text(new, encoding="utf-8")
    return new != old


def doc_block(doc: Path) -> str:
    """The text between the results markers of ``doc``."""
    old = Path(doc).read_text(encoding="utf-8")
    a, b = old.find(DOC_BEGIN), old.find(DOC_END)
    if a < 0 or b < a:
        raise ValueError(f"{doc}: the results markers are missing")
    return old[a + len(DOC_BEGIN):b].strip("\n")
