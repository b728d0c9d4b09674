"""Claims C1-C6 of the DC-motor paper, each with a verdict computed from the data.

Each claim is split into substantive parts (one per variant, or one per half of the claim). A
part holds (True), fails (False), is reversed (:data:`REV`: the compared pair is significant in
the direction opposite to the claim's) or cannot be tested (None: so few pairs that even the
most extreme outcome cannot reach the significance level). Conditions that only make a test
possible are preconditions, never parts: a claim needs every experiment it compares and, in
each, every one of the paper's nine variants (``NEEDS``). The verdict (docs/statistics.md,
"Claims and verdict rules"), the first rule that applies:

  not tested: missing ...   an experiment, or a variant of one, the claim needs has no runs
  not tested: ...           no part could be tested (the reason follows the colon)
  reversed                  some part is significant in the opposite direction
  reproduced                every part was tested and holds
  partly reproduced         some part holds
  not reproduced            otherwise (every tested part fails)

Only the claims made of paired comparisons (C1-C4) have parts that can be reversed; C5 (a
ranking) and C6 (counts of bound violations) have none.

The raw two-sided signed-rank p decides (as in the paper); the Holm-corrected p is reported beside it.
Every rule is also applied to the paper's own published values (column ``paper``), as a check
that the rule encodes the claim.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from motorde.analysis import published, statistics

REPRODUCED, PARTLY, NOT_REPRODUCED, NOT_TESTED = "reproduced", "partly reproduced", "not reproduced", "not tested"
REVERSED = "reversed"
REV = "reversed"  # the state of a part significant in the opposite direction (a verdict of its own too)
VERDICTS = (REPRODUCED, PARTLY, NOT_REPRODUCED, REVERSED, NOT_TESTED)  # every verdict, "not tested" a prefix
STATEMENTS = {
    "C1": "Every Exp 1 variant beats its Exp 2 counterpart (signed-rank p < 0.001).",
    "C2": "Every Exp 1 variant beats its Exp 3 counterpart (signed-rank p < 0.001).",
    "C3": "Every Exp 1 variant beats NSGA-II (signed-rank p < 0.01).",
    "C4": "7 of the 9 Exp 1 variants beat PSO at p < 0.10, and PSO beats rand/2/dir.",
    "C5": "current-to-rand/1 is the best Exp 1 variant and rand/2/dir the worst (Table 2).",
    "C6": "NSGA-II exceeds the u bound at times; MDE-IIP-NDSM (Exp 1) never does.",
}
ALPHA = {"C1": 0.001, "C2": 0.001, "C3": 0.01, "C4": 0.10}
N_VARIANTS = 9
# The (experiment, algorithm) runs each claim needs; without any of them it is "not tested".
NEEDS = {"C1": (("exp1", "mde"), ("exp2", "mde")), "C2": (("exp1", "mde"), ("exp3", "mde")),
         "C3": (("exp1", "mde"), ("exp4", "nsga2")), "C4": (("exp1", "mde"), ("exp4", "pso")),
         "C5": (("exp1", "mde"),), "C6": (("exp1", "mde"), ("exp4", "nsga2"))}


def is_tested(verdict) -> bool:
    """Whether a verdict says something about the claim (not "not tested[: why]")."""
    return isinstance(verdict, str) and bool(verdict) and not verdict.startswith(NOT_TESTED)


def not_tested(reason: str) -> str:
    return f"{NOT_TESTED}: {reason}"


def verdict(parts: list, missing: list[str] | tuple = (), untestable: str = "no part could be tested") -> str:
    """The verdict of a claim from its substantive parts (module docstring); ``missing``: the
    needed experiments and variants without runs (:func:`missing_parts`); ``untestable``: why,
    when no part could be tested."""
    if missing:
        return not_tested("missing " + ", ".join(missing))
    tested = [p for p in parts if p is not None]
    if not tested:
        return not_tested(untestable)
    if any(isinstance(p, str) and p == REV for p in tested):
        return REVERSED
    if len(tested) == len(parts) and all(p is True for p in tested):
        return REPRODUCED
    if any(p is True for p in tested):
        return PARTLY
    return NOT_REPRODUCED


def paper_variants() -> list[str]:
    """The nine MDE variants of the paper's Tables 2-4, in Table 2's order."""
    return [r["variant"] for r in published.performance_table("table2")["rows"]]


def missing_parts(claim: str, experiments: dict, needs: tuple | None = None) -> list[str]:
    """What ``claim`` needs (``NEEDS[claim]``, or ``needs``: (experiment, algorithm) pairs) and
    has no runs of: whole (experiment, algorithm) pairs ("exp2 (mde)"), or the paper's variants
    missing from an MDE experiment ("exp1 variants rand/1/bin, best/1/exp")."""
    out = []
    for exp, alg in (NEEDS[claim] if needs is None else needs):
        e = experiments.get(exp)
        runs = None if e is None else e.select(alg)
        if runs is None or runs.empty:
            out.append(f"{exp} ({alg})")
            continue
        if alg == "mde":
            have = set(runs["variant"].astype(str))
            lack = [v for v in paper_variants() if v not in have]
            if lack:
                out.append(f"{exp} variant{'s' * (len(lack) > 1)} " + ", ".join(lack))
    return out


def missing_experiments(claim: str, experiments: dict) -> list[str]:
    """The needed (experiment, algorithm) pairs of ``claim`` that have no runs, as labels."""
    return [m for m in missing_parts(claim, experiments) if m.endswith(")")]


@dataclass(frozen=True)
class Rec:
    """One signed-rank comparison reduced to what a claim needs."""
    variant: str
    against: str        # algorithm (nsga2, pso) or experiment (exp2, exp3)
    r_plus: float
    r_minus: float
    p: float
    n: int
    p_holm: float = float("nan")


def recs_from_comparisons(comps) -> list[Rec]:
    """The report's Tables 6-8 comparisons (dc_tables.comparisons) as :class:`Rec` rows."""
    return _recs_from_comparisons(comps)


def recs_from_paper(table: str) -> list[Rec]:
    """The paper's Table 6, 7 or 8 as :class:`Rec` rows (n = its 30 runs)."""
    return _recs_from_paper(table)


def _recs_from_comparisons(comps) -> list[Rec]:
    out = []
    for c in comps:
        a = c.against["algorithm"] if c.against["algorithm"] != "mde" else c.against["experiment"]
        if c.test is None or c.test.method == "none":
            out.append(Rec(c.variant, a, np.nan, np.nan, np.nan, 0))
        else:
            out.append(Rec(c.variant, a, c.test.r_plus, c.test.r_minus, c.test.p, c.test.n_used, c.p_holm))
    return out


def _recs_from_paper(table: str) -> list[Rec]:
    n = published.n_runs()
    out = []
    for r in published.wilcoxon_table(table)["rows"]:
        a = r["against"]
        out.append(Rec(r["variant"], a["algorithm"] if a["algorithm"] != "mde" else a["experiment"],
                       r["r_plus"], r["r_minus"], float(r["p"]), n))
    return out


def _wins(rec: Rec, alpha: float, first_better: bool = True):
    """The part of one comparison: True (significant at ``alpha`` in the stated direction),
    :data:`REV` (significant in the opposite one), None (untestable: no pairs, or no outcome of
    n pairs could reach ``alpha``), False (otherwise)."""
    if rec.n == 0 or not np.isfinite(rec.p):
        return None
    better = rec.r_plus > rec.r_minus if first_better else rec.r_minus > rec.r_plus
    worse = rec.r_minus > rec.r_plus if first_better else rec.r_plus > rec.r_minus
    if better and rec.p < alpha:
        return True
    if worse and rec.p < alpha:
        return REV
    if statistics.min_attainable_p(rec.n) >= alpha:
        return None  # underpowered: no outcome of n pairs could reach alpha
    return False


def _fmt_p(p: float) -> str:
    return "–" if not np.isfinite(p) else f"{p:.2g}"


def _fmt_rec(r: Rec) -> str:
    return f"{r.variant} (R+ {r.r_plus:g}, R- {r.r_minus:g}, p {_fmt_p(r.p)}, Holm {_fmt_p(r.p_holm)})"


def _untestable(recs: list[Rec], alpha: float) -> str:
    ns = sorted({r.n for r in recs})
    if not ns or ns == [0]:
        return "no paired runs"
    n = max(ns)
    return f"too few pairs for p < {alpha:g} ({n} pairs: smallest attainable p {statistics.min_attainable_p(n):.2g})"


def _every_variant(recs: list[Rec], alpha: float) -> tuple[str, str]:
    # a variant without a comparison is an untested part: "every variant" cannot hold without it
    parts = [_wins(r, alpha) for r in recs] + [None] * max(0, N_VARIANTS - len(recs))
    ok = [r.variant for r, w in zip(recs, parts) if w is True]
    bad = [_fmt_rec(r) for r, w in zip(recs, parts) if w is False]
    rev = [_fmt_rec(r) for r, w in zip(recs, parts) if isinstance(w, str)]
    untested = [r.variant + (f" (n={r.n}: min p {statistics.min_attainable_p(r.n):.2g})" if r.n else " (no pairs)")
                for r, w in zip(recs, parts) if w is None]
    holm_ok = sum(1 for r in recs if np.isfinite(r.p_holm) and r.p_holm < alpha and r.r_plus > r.r_minus)
    ev = [f"{len(ok)}/{len(recs)} variants significant at p < {alpha:g}"]
    if any(np.isfinite(r.p_holm) for r in recs):
        ev.append(f"{holm_ok} after Holm")
    if rev:
        ev.append(f"reversed (significant the other way): {len(rev)}: " + "; ".join(rev))
    if bad:
        ev.append("fail: " + "; ".join(bad))
    if untested:
        ev.append("untested: " + "; ".join(untested))
    return verdict(parts, untestable=_untestable(recs, alpha)), ". ".join(ev)


def _c4(recs: list[Rec]) -> tuple[str, str]:
    """Part A: at least 7 of the 9 Exp 1 variants beat PSO; it is reversed when a variant other
    than rand/2/dir is significantly worse than PSO (the paper: "only PSO is better in 11.11 %,
    i.e. in rand/2/dir"). Part B: PSO beats rand/2/dir; reversed when rand/2/dir is
    significantly better than PSO."""
    alpha = ALPHA["C4"]
    wins = {r.variant: _wins(r, alpha) for r in recs}
    n_win = sum(1 for w in wins.values() if w is True)
    n_unknown = sum(1 for w in wins.values() if w is None) + max(0, N_VARIANTS - len(wins))
    others_rev = [_fmt_rec(r) for r in recs if r.variant != "rand/2/dir" and isinstance(wins[r.variant], str)]
    if others_rev:
        part_a = REV
    elif n_win >= 7:
        part_a = True
    elif n_win + n_unknown < 7:
        part_a = False
    else:
        part_a = None
    r2 = next((r for r in recs if r.variant == "rand/2/dir"), None)
    part_b = _wins(r2, alpha, first_better=False) if r2 is not None else None
    ev = [f"{n_win}/{len(wins)} Exp 1 variants beat PSO at p < {alpha:g} ({n_unknown} untested)"]
    if others_rev:
        ev.append("PSO significantly better than: " + "; ".join(others_rev))
    shown = {True: "PSO better", None: "untestable", False: "not shown", REV: "rand/2/dir significantly better (reversed)"}
    ev.append("PSO vs rand/2/dir: " + ("not run" if r2 is None or r2.n == 0 else
                                       f"R+ {r2.r_plus:g}, R- {r2.r_minus:g}, p {_fmt_p(r2.p)} -> {shown[part_b]}"))
    return verdict([part_a, part_b], untestable=_untestable(recs, alpha)), ". ".join(ev)


def _rank_variants(means: dict[str, tuple[float, float]]) -> list[str]:
    """Variants ordered best first by (fraction of diverged runs, mean of per-run mean |e|)."""
    return sorted((v for v, (frac, m) in means.items() if np.isfinite(m) or frac > 0),
                  key=lambda v: (means[v][0], means[v][1] if np.isfinite(means[v][1]) else np.inf))


def _c5(means: dict[str, tuple[float, float]]) -> tuple[str, str]:
    """Part A: current-to-rand/1 ranks first; part B: rand/2/dir ranks last. A ranking of fewer
    than the nine variants cannot establish either ("not tested: missing ...", from
    :func:`missing_parts`); here a variant absent from the ranking leaves its part untested."""
    order = _rank_variants(means)
    if len(order) < 2:
        return not_tested(f"{len(order)} Exp 1 variant(s) with results; need the paper's {N_VARIANTS}"), \
            f"{len(order)} Exp 1 variant(s) with results"
    part_a = (order[0] == "current-to-rand/1") if "current-to-rand/1" in order else None
    part_b = (order[-1] == "rand/2/dir") if "rand/2/dir" in order else None
    ev = f"best {order[0]} ({means[order[0]][1]:.4g}), worst {order[-1]} ({means[order[-1]][1]:.4g}) of " \
         f"{len(order)} variants: " + " < ".join(order)
    return verdict([part_a, part_b]), ev


def _c6(experiments) -> tuple[str, str]:
    ev = []
    exp4, exp1 = experiments.get("exp4"), experiments.get("exp1")
    part_a = part_b = None
    if exp4 is not None and not exp4.select("nsga2").empty and "u_violations" in exp4.runs:
        v = exp4.select("nsga2")["u_violations"].fillna(0)
        part_a = bool((v > 0).any())
        ev.append(f"NSGA-II: {int((v > 0).sum())}/{len(v)} runs exceed the u bounds ({int(v.sum())} steps)")
        if (exp4.config.get("plant", {}) or {}).get("clip_u"):
            ev.append("exp4 has plant.clip_u on (the plant saturates u; commanded u is counted)")
    else:
        ev.append("NSGA-II: no runs")
    if exp1 is not None and not exp1.select("mde").empty and "u_violations" in exp1.runs:
        v = exp1.select("mde")["u_violations"].fillna(0)
        part_b = bool((v == 0).all())
        lo, hi = exp1.u_bounds()
        ev.append(f"Exp 1 MDE: {int((v > 0).sum())}/{len(v)} runs exceed [{lo:g}, {hi:g}] V ({int(v.sum())} steps)")
    else:
        ev.append("Exp 1 MDE: no runs")
    return verdict([part_a, part_b]), "; ".join(ev)


def _paper_rule(claim: str) -> str:
    if claim in ("C1", "C2", "C3"):
        table = {"C1": "table6", "C2": "table7", "C3": "table8"}[claim]
        recs = _recs_from_paper(table)
        if claim == "C3":
            recs = [r for r in recs if r.against == "nsga2"]
        return _every_variant(recs, ALPHA[claim])[0]
    if claim == "C4":
        return _c4([r for r in _recs_from_paper("table8") if r.against == "pso"])[0]
    if claim == "C5":
        rows = published.performance_table("table2")["rows"]
        return _c5({r["variant"]: (0.0, float(r["mean"])) for r in rows})[0]
    return "n/a (not in the tables)"


def evaluate(experiments: dict, summaries: dict, comps: dict) -> list[dict]:
    """Claims rows: claim, statement, verdict, evidence, paper (the same rule on the paper's values)."""
    rows = []
    t6 = _recs_from_comparisons(comps.get("table6", []))
    t7 = _recs_from_comparisons(comps.get("table7", []))
    t8 = _recs_from_comparisons(comps.get("table8", []))
    results = {
        "C1": _every_variant(t6, ALPHA["C1"]),
        "C2": _every_variant(t7, ALPHA["C2"]),
        "C3": _every_variant([r for r in t8 if r.against == "nsga2"], ALPHA["C3"]),
        "C4": _c4([r for r in t8 if r.against == "pso"]),
    }
    means = {}
    for (exp, alg, var), s in summaries.items():
        if exp == "exp1" and alg == "mde" and s.n_runs:
            means[var] = (s.n_diverged / s.n_runs, s.mean)
    results["C5"] = _c5(means)
    results["C6"] = _c6(experiments)
    for claim, (v, ev) in results.items():
        missing = missing_parts(claim, experiments)
        if missing:
            v, ev = verdict([], missing), "needs runs of " + ", ".join(missing) + ". " + ev
        rows.append({"claim": claim, "statement": STATEMENTS[claim], "verdict": v, "evidence": ev,
                     "paper": _paper_rule(claim)})
    return rows
