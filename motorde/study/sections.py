"""The reading study in the report and in docs/readings.md: the responses' names, the main-effects
figure, the fitted-versus-default comparison, the report's study sections and the generated
results section of docs/readings.md (``scripts/readings_doc.py``).
"""
from __future__ import annotations

import math
from pathlib import Path
from typing import Iterable

import numpy as np
import pandas as pd

from motorde.analysis import published
from motorde.study.effects import response_role
from motorde.study.scoring import RESPONSES, score_point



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
    report), so the document cannot drift from them (tests/study/test_sections.py).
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
