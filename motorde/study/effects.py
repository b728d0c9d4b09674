"""The reading-robustness study's effects, the protocol's choices and the claims' robustness, all
computed from the table of scores (design.csv, :mod:`motorde.study.scoring`).

Main effect of a factor on a response: mean over the points at its +1 level minus the mean at
its -1 level (a balanced two-level design makes this the least-squares main effect); a factor
of more levels has one effect per level other than the default, against the default.

The protocol (the study file's ``protocol``; docs/readings.md "The protocol") decides what ranks
the follow-up factors (:func:`followup_plan`) and which point is the fitted reading
(:func:`choose_fit`): the fit responses only, so that no hold-out response enters any choice
(tests/study/test_effects.py permutes them and finds the same choices).
"""
from __future__ import annotations

from typing import Iterable

import numpy as np
import pandas as pd

from motorde.analysis import claims as claims_mod
from motorde.study.scoring import CLAIM_EXPERIMENTS, CVT_CLAIM_IDS, FIT_EXPERIMENTS, RESPONSES
from motorde.study.study_file import level_index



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
    read: permuting them leaves the plan as it is (tests/study/test_effects.py).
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
