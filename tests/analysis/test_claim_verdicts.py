"""Every verdict of every claim C1-C6 on constructed data: reproduced only when every part
holds, reversed when a compared pair is significant the other way, not reproduced when the
substantive parts fail, "not tested: missing ..." when a needed experiment or variant is
missing, partly otherwise. "All 9 variants present" is a precondition, never a passed part."""
from __future__ import annotations

from types import SimpleNamespace

import pandas as pd
import pytest

from motorde.analysis import claims
from motorde.analysis.claims import NOT_REPRODUCED, NOT_TESTED, PARTLY, REPRODUCED, REVERSED

VARIANTS = ["rand/1/bin", "best/1/bin", "rand/1/exp", "best/1/exp", "current-to-best/1/bin",
            "current-to-rand/1/bin", "current-to-best/1", "current-to-rand/1", "rand/2/dir"]
WIN = (465.0, 0.0, 1.9e-9)     # Exp 1 variant better in all 30 pairs
LOSE = (0.0, 465.0, 1.9e-9)    # the other way round
TIE = (240.0, 225.0, 0.88)     # no significant difference


class FakeExp:
    """What claims.py reads from a loaded experiment: runs, select(), u_bounds(), config."""

    def __init__(self, rows: list[dict], u_max: float = 36.0):
        self.runs = pd.DataFrame(rows, columns=["algorithm", "variant", "seed", "u_violations"])
        self.config = {"controller": {"u_min": 0.0, "u_max": u_max}}

    def select(self, algorithm, variant=None):
        df = self.runs[self.runs["algorithm"] == algorithm]
        return df if variant is None else df[df["variant"] == variant]

    def u_bounds(self):
        return 0.0, self.config["controller"]["u_max"]


def _exp(alg_variants: list[tuple[str, str]], violations: int = 0) -> FakeExp:
    return FakeExp([{"algorithm": a, "variant": v, "seed": s, "u_violations": violations}
                    for a, v in alg_variants for s in range(3)])


def _comp(variant: str, exp: str, alg: str, outcome: tuple, n: int = 30):
    r_plus, r_minus, p = outcome
    test = SimpleNamespace(method="exact", r_plus=r_plus, r_minus=r_minus, p=p, n_used=n)
    return SimpleNamespace(variant=variant, against={"experiment": exp, "algorithm": alg, "variant": variant},
                           test=test, p_holm=p)


def world(t6=None, t7=None, t8_nsga2=None, t8_pso=None, means=None, nsga2_viol=3, mde_viol=0,
          drop=(), n=30):
    """Inputs of claims.evaluate; each table given as {variant: outcome} (default: every variant wins)."""
    def table(given, exp, alg):
        given = given if given is not None else {v: WIN for v in VARIANTS}
        return [_comp(v, exp, alg, o, n) for v, o in given.items()]

    comps = {"table6": table(t6, "exp2", "mde"), "table7": table(t7, "exp3", "mde"),
             "table8": table(t8_pso, "exp4", "pso") + table(t8_nsga2, "exp4", "nsga2")}
    means = means if means is not None else {v: 0.5 for v in VARIANTS} | {"current-to-rand/1": 0.1, "rand/2/dir": 0.9}
    summaries = {("exp1", "mde", v): SimpleNamespace(n_runs=30, n_diverged=0, mean=m) for v, m in means.items()}
    mde = [("mde", v) for v in means]
    experiments = {"exp1": _exp(mde, mde_viol), "exp2": _exp(mde), "exp3": _exp(mde),
                   "exp4": FakeExp([{"algorithm": a, "variant": a, "seed": s, "u_violations": nsga2_viol if a == "nsga2" else 0}
                                    for a in ("nsga2", "pso") for s in range(3)])}
    for d in drop:
        exp, _, alg = d.partition(":")
        if alg:
            experiments[exp] = FakeExp([r for r in experiments[exp].runs.to_dict("records") if r["algorithm"] != alg])
        else:
            experiments.pop(exp)
    return experiments, summaries, comps


def verdicts(**kw) -> dict[str, str]:
    return {r["claim"]: r["verdict"] for r in claims.evaluate(*world(**kw))}


def untested(v: str) -> bool:
    return v.startswith(NOT_TESTED + ": ")


HALF = {v: (WIN if i < 5 else TIE) for i, v in enumerate(VARIANTS)}
ALL_TIE = {v: TIE for v in VARIANTS}
ONE_LOSES = {**{v: WIN for v in VARIANTS}, "best/1/bin": LOSE}


@pytest.mark.parametrize("claim, table, missing", [("C1", "t6", "exp2"), ("C2", "t7", "exp3"),
                                                    ("C3", "t8_nsga2", "exp4:nsga2")])
def test_every_variant_claims(claim, table, missing):
    assert verdicts()[claim] == REPRODUCED
    assert verdicts(**{table: HALF})[claim] == PARTLY
    assert verdicts(**{table: ALL_TIE})[claim] == NOT_REPRODUCED
    # one variant significantly the other way refutes "every variant" outright
    assert verdicts(**{table: ONE_LOSES})[claim] == REVERSED
    assert verdicts(**{table: {v: LOSE for v in VARIANTS}})[claim] == REVERSED
    assert verdicts(**{table: {**HALF, "rand/2/dir": LOSE}})[claim] == REVERSED
    # the other way but not significant is a failed part, not a reversal
    assert verdicts(**{table: {**ALL_TIE, "best/1/bin": (225.0, 240.0, 0.88)}})[claim] == NOT_REPRODUCED
    label = {"exp2": "exp2 (mde)", "exp3": "exp3 (mde)", "exp4:nsga2": "exp4 (nsga2)"}[missing]
    assert verdicts(drop=[missing])[claim] == f"{NOT_TESTED}: missing {label}"
    # 3 pairs cannot reach p < 0.01 whatever happens: every part untestable
    v = verdicts(**{table: {v: (6.0, 0.0, 0.25) for v in VARIANTS}}, n=3)[claim]
    assert untested(v) and "too few pairs" in v
    # a variant without a comparison is an untested part, not a pass
    assert verdicts(**{table: {v: WIN for v in VARIANTS[:8]}})[claim] == PARTLY


def test_c4_seven_of_nine_and_pso_beats_rand2dir():
    seven = {v: (WIN if i < 7 else TIE) for i, v in enumerate(VARIANTS)}
    seven_r2d_lose = {**seven, "rand/2/dir": LOSE}  # PSO better than rand/2/dir
    assert verdicts(t8_pso=seven_r2d_lose)["C4"] == REPRODUCED
    assert verdicts(t8_pso=seven)["C4"] == PARTLY                       # PSO not better than rand/2/dir
    assert verdicts(t8_pso={v: TIE for v in VARIANTS})["C4"] == NOT_REPRODUCED
    assert verdicts(t8_pso={**{v: TIE for v in VARIANTS}, "rand/2/dir": LOSE})["C4"] == PARTLY
    assert untested(verdicts(t8_pso=seven_r2d_lose, drop=["exp4:pso"])["C4"])


def test_c4_reversed_when_pso_beats_a_variant_other_than_rand2dir_or_loses_to_rand2dir():
    seven = {v: (WIN if i < 7 else TIE) for i, v in enumerate(VARIANTS)}
    # the paper's own pattern: rand/2/dir loses to PSO significantly, which the claim expects
    assert verdicts(t8_pso={**seven, "rand/2/dir": LOSE})["C4"] == REPRODUCED
    # PSO significantly better than an Exp 1 variant other than rand/2/dir: "only rand/2/dir" is reversed
    assert verdicts(t8_pso={**seven, "rand/2/dir": LOSE, "current-to-best/1": LOSE})["C4"] == REVERSED
    # rand/2/dir significantly better than PSO: part B reversed
    assert verdicts(t8_pso={**seven, "rand/2/dir": WIN})["C4"] == REVERSED


def test_c5_best_and_worst_variant():
    base = {v: 0.5 for v in VARIANTS}
    assert verdicts(means={**base, "current-to-rand/1": 0.1, "rand/2/dir": 0.9})["C5"] == REPRODUCED
    assert verdicts(means={**base, "current-to-rand/1": 0.1, "rand/1/bin": 0.9})["C5"] == PARTLY
    # today's committed results: best/1/bin best, rand/1/bin worst -> both halves fail
    assert verdicts(means={**base, "best/1/bin": 0.1, "rand/1/bin": 0.9})["C5"] == NOT_REPRODUCED
    # the mirror image is not "reversed": a ranking has no significance to be reversed with
    assert verdicts(means={**base, "rand/2/dir": 0.1, "current-to-rand/1": 0.9})["C5"] == NOT_REPRODUCED
    assert verdicts(drop=["exp1"])["C5"] == f"{NOT_TESTED}: missing exp1 (mde)"


def test_incomplete_variants_give_not_tested_naming_them():
    five = {v: 0.5 for v in VARIANTS[:4]} | {"current-to-rand/1": 0.1, "rand/2/dir": 0.9}
    v = verdicts(means=five)
    missing = "missing exp1 variants current-to-best/1/bin, current-to-rand/1/bin, current-to-best/1"
    # a subset ranking cannot establish best/worst, and cannot refute them either: incomplete is untested
    assert v["C5"] == f"{NOT_TESTED}: {missing}"
    assert verdicts(means={**five, "best/1/bin": 0.05, "rand/1/bin": 1.0})["C5"] == f"{NOT_TESTED}: {missing}"
    # every claim over Exp 1's variants is incomplete with them missing, whatever its tests say
    for claim in ("C3", "C4", "C6"):
        assert v[claim] == f"{NOT_TESTED}: {missing}", claim
    for claim, other in (("C1", "exp2"), ("C2", "exp3")):  # both sides lack them, and both are named
        assert v[claim] == f"{NOT_TESTED}: {missing}, {other}{missing[len('missing exp1'):]}", claim


def test_c6_nsga2_exceeds_mde_never():
    assert verdicts(nsga2_viol=3, mde_viol=0)["C6"] == REPRODUCED
    assert verdicts(nsga2_viol=3, mde_viol=2)["C6"] == PARTLY
    assert verdicts(nsga2_viol=0, mde_viol=2)["C6"] == NOT_REPRODUCED
    assert verdicts(nsga2_viol=3, mde_viol=0, drop=["exp4:nsga2"])["C6"] == f"{NOT_TESTED}: missing exp4 (nsga2)"
    assert verdicts(nsga2_viol=3, mde_viol=0, drop=["exp4"])["C6"] == f"{NOT_TESTED}: missing exp4 (nsga2)"


def test_verdict_rule_order():
    v = claims.verdict
    assert v([True, claims.REV, None], missing=["exp2 (mde)"]) == f"{NOT_TESTED}: missing exp2 (mde)"
    assert v([None, None]) == f"{NOT_TESTED}: no part could be tested"
    assert v([True, True, claims.REV]) == REVERSED      # reversed before every other verdict
    assert v([claims.REV, None]) == REVERSED
    assert v([True, True]) == REPRODUCED
    assert v([True, None]) == PARTLY and v([True, False]) == PARTLY
    assert v([False, None]) == NOT_REPRODUCED
    assert claims.is_tested(REVERSED) and not claims.is_tested(f"{NOT_TESTED}: missing exp1 (mde)")


def test_a_missing_experiment_is_named_in_the_evidence():
    row = next(r for r in claims.evaluate(*world(drop=["exp4:nsga2"])) if r["claim"] == "C6")
    assert row["evidence"].startswith("needs runs of exp4 (nsga2)")


@pytest.mark.parametrize("claim, table, alpha", [("C1", "t6", 0.001), ("C2", "t7", 0.001),
                                                 ("C3", "t8_nsga2", 0.01), ("C4", "t8_pso", 0.10)])
def test_each_claim_decides_at_its_own_alpha(claim, table, alpha):
    """Boundary cases of each claim's level: p just below it holds, p at it or just above fails
    (a C1 level of 0.01 instead of 0.001 used to pass every test)."""
    assert claims.ALPHA[claim] == alpha

    def at(p):
        outcome = (400.0, 65.0, p)  # the Exp 1 variant better, significance given by p
        given = {v: outcome for v in VARIANTS}
        if claim == "C4":  # 7 of 9 at the level, and PSO significantly better than rand/2/dir
            given = {v: (outcome if i < 7 else TIE) for i, v in enumerate(VARIANTS)} | {"rand/2/dir": LOSE}
        return verdicts(**{table: given})[claim]

    assert at(alpha * 0.99) == REPRODUCED
    assert at(alpha) != REPRODUCED and at(alpha * 1.01) != REPRODUCED
    # the next level up (0.01 for C1/C2, 0.1 for C3, 0.2 for C4) is far from enough
    assert at(min(10 * alpha, 0.2) * 0.9) != REPRODUCED


def test_c6_mixed_violations():
    """'MDE never exceeds the bound' must hold in every Exp 1 run: one violating run among clean
    ones fails it ("any run" instead of "every run" used to pass); 'NSGA-II exceeds it at times'
    needs only one run that does."""
    experiments, summaries, comps = world(nsga2_viol=0, mde_viol=0)
    exp1 = experiments["exp1"]
    exp1.runs.loc[exp1.runs.index[0], "u_violations"] = 4      # one Exp 1 run of many exceeds
    exp4 = experiments["exp4"]
    nsga2 = exp4.runs.index[exp4.runs["algorithm"] == "nsga2"]
    exp4.runs.loc[nsga2[0], "u_violations"] = 2                # one NSGA-II run of three exceeds
    row = next(r for r in claims.evaluate(experiments, summaries, comps) if r["claim"] == "C6")
    assert row["verdict"] == PARTLY, row
    assert "NSGA-II: 1/3 runs exceed" in row["evidence"] and "Exp 1 MDE: 1/" in row["evidence"]
    exp1.runs["u_violations"] = 0                              # every Exp 1 run clean: both halves hold
    assert next(r for r in claims.evaluate(experiments, summaries, comps) if r["claim"] == "C6")["verdict"] \
        == REPRODUCED
