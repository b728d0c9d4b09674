"""What `motorde compare` writes of a :class:`motorde.analysis.compare.Comparison`: its tables
(csv, md, tex), the critical-difference diagrams, the median/IQR LaTeX table with the best group
in bold, COMPARE.md's summary and the lines the terminal shows.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd

from motorde.analysis import statistics
from motorde.analysis.tables import Table, md_code, md_text, tex_escape, to_markdown, write_table
from motorde.core.errors import UserError
from motorde.analysis.compare import Comparison


def test_names(c: Comparison) -> list[str]:
    """The tests the comparison used, in the order they appear."""
    names = [p.test for p in c.pairwise if not p.test.startswith("none")] + \
        [f"{f.test} ({f.posthoc_name} post-hoc)" for f in c.friedman]
    return list(dict.fromkeys(names))


def tables(c: Comparison) -> list[Table]:
    better = "lower" if c.lower_is_better else "higher"
    summ = Table("compare_summary", f"{c.metric} per group ({better} is better)", c.summary,
                 ["mean, std (sample, ddof = 1), median, IQR (q3 - q1), best over the finite runs; worst is inf when a "
                  "run diverged. deterministic: one run (a baseline such as the oracle or the nominal controller), "
                  "compared by a one-sample test against its value."])
    rec = [{"stratum": p.stratum, "first": p.first, "second": p.second, "family": p.family, "test": p.test,
            "n first": p.n_first, "n second": p.n_second, "pairs": p.pairs, "R+": p.r_plus, "R-": p.r_minus,
            "t": p.statistic, "p": p.p, "p Holm": p.p_holm, "method": p.method, "A12": p.a12,
            "A12 CI low": p.a12_ci[0], "A12 CI high": p.a12_ci[1], "Cliff's delta": p.cliffs_delta,
            "delta size": statistics.cliffs_magnitude(p.cliffs_delta), "median diff": p.shift[0],
            "median diff CI low": p.shift[1], "median diff CI high": p.shift[2], "CI level": p.shift[3],
            "unpaired because": p.why_unpaired} for p in c.pairwise]
    cols = ["stratum", "first", "second", "family", "test", "n first", "n second", "pairs", "R+", "R-", "t", "p",
            "p Holm", "method", "A12", "A12 CI low", "A12 CI high", "Cliff's delta", "delta size", "median diff",
            "median diff CI low", "median diff CI high", "CI level", "unpaired because"]
    pw = Table("compare_pairwise", f"Pairwise tests on {c.metric}", pd.DataFrame(rec, columns=cols),
               ["family pairwise: groups of runs against each other, Holm over these rows. family baseline: runs "
                "against a deterministic group (one run): a one-sample test against its value, Holm over these rows "
                "only. signed-rank: two-sided Wilcoxon signed-rank paired by seed; rank-sum: two-sided Mann-Whitney "
                "U, used when the seeds differ (the reason is given); paired t / Welch t / one-sample t when the "
                "data are normal (see the test choice). R+ = ranks where the first group is better. A12 = P(a run "
                "of the first group is better), 95% percentile-bootstrap CI; Cliff's delta = 2 A12 - 1 (Romano's "
                "magnitudes); median diff: Hodges-Lehmann median difference (> 0: the first is better) with the "
                "distribution-free CI of the signed-rank / rank-sum test and the level it attains (inf: too few "
                "runs to reach 95%)."])
    frec = [{"stratum": f.stratum, "test": f.test, "groups": len(f.groups), "blocks (seeds)": len(f.blocks),
             "statistic": f.statistic, "df": ", ".join(map(str, f.df)), "p": f.p, "post-hoc": f.posthoc_name,
             "Nemenyi CD": f.critical_difference if f.test == "Friedman" else np.nan,
             "best (mean rank)": min(f.mean_ranks, key=f.mean_ranks.get),
             "left out": ", ".join(f.excluded)} for f in c.friedman]
    fr = Table("compare_friedman", f"Friedman / repeated-measures ANOVA tests on {c.metric}", pd.DataFrame(frec, columns=[
        "stratum", "test", "groups", "blocks (seeds)", "statistic", "df", "p", "post-hoc", "Nemenyi CD",
        "best (mean rank)", "left out"]),
        ["Blocks are the seeds every group holds; groups with under half the largest seed count (deterministic "
         "baselines) are left out. statistic: Friedman's chi2, or the ANOVA's F with its df. "
         f"Nemenyi CD at alpha = {c.alpha:g}, in mean-rank units (rank 1 = best)."])
    ph_rows = []
    for f in c.friedman:
        for i, a in enumerate(f.groups):
            for b in f.groups[i + 1:]:
                ph_rows.append({"stratum": f.stratum, "first": a, "second": b, "mean rank first": f.mean_ranks[a],
                                "mean rank second": f.mean_ranks[b], "p": float(f.posthoc.loc[a, b]),
                                "post-hoc": f.posthoc_name})
    ph = Table("compare_posthoc", f"Post-hoc tests on {c.metric}", pd.DataFrame(ph_rows, columns=[
        "stratum", "first", "second", "mean rank first", "mean rank second", "p", "post-hoc"]))
    crec = [{"stratum": s, "tests": "parametric" if ch.parametric else "rank", "why": ch.reason,
             "normality (Shapiro-Wilk p, alpha/k)": ", ".join(f"{g} {p:.3g}" for g, p in ch.normality.items()
                                                            if np.isfinite(p)) + f" (alpha/k {ch.normality_alpha:.3g})",
             "equal variances": f"{ch.homoscedasticity} p {ch.homoscedasticity_p:.3g}" if ch.homoscedasticity else ""}
            for s, ch in c.choices.items()]
    ch = Table("compare_test_choice", "Which test, and why", pd.DataFrame(crec, columns=[
        "stratum", "tests", "why", "normality (Shapiro-Wilk p, alpha/k)", "equal variances"]),
        [f"--test {c.test_mode}. auto follows autorank (Herbold 2020): Shapiro-Wilk per group at alpha/k; Bartlett "
         "(all normal) or Levene; parametric only when every group is normal (and, for >= 3 groups, variances "
         f"are equal) and has >= {statistics.MIN_PARAMETRIC} runs."])
    return [summ, pw, fr, ph, ch]


def _slug(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9._=-]+", "-", text).strip("-")[:80] or "all"


def figures(c: Comparison, fdir: Path) -> list[Path]:
    """A critical-difference diagram per Friedman stratum; PNG and PDF (no creation date)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import scikit_posthocs as sp

    from motorde.analysis.figures import color_of, save

    fdir.mkdir(parents=True, exist_ok=True)
    out = []
    for f in c.friedman:
        if f.test != "Friedman":
            continue  # mean ranks and a rank post-hoc belong to the Friedman test only
        fig, ax = plt.subplots(figsize=(8, 1.4 + 0.28 * len(f.groups)))
        palette = {g: color_of(g) for g in f.groups}
        sp.critical_difference_diagram(pd.Series(f.mean_ranks), f.posthoc, ax=ax, alpha=c.alpha,
                                       color_palette=palette)
        ax.set_title(f"{c.metric}, {f.stratum}: mean rank (1 = best); bars join groups the\n"
                     f"{f.posthoc_name} test does not separate at alpha = {c.alpha:g}", fontsize=8)
        fig.tight_layout()
        out.append(save(fig, fdir, f"cd_{_slug(f.stratum)}")[0])
    return out


def _fmt_cell(med: float, iqr: float) -> str:
    if not np.isfinite(med):
        return "--"
    return f"{med:.3g}_{{{iqr:.2g}}}" if np.isfinite(iqr) else f"{med:.3g}"


def latex_table(c: Comparison, reference: str | None = None) -> tuple[str, pd.DataFrame]:
    """The comparison as a table in the style of jMetalPy's lab: a row per stratum, a column per
    group, each cell the median with the IQR as subscript, the best median of a row in bold, and
    +/-/= against ``reference`` (default: the first group) by the test of that pair at alpha,
    Holm-adjusted in its family; the caption names the tests. Also the same table as a frame."""
    s = c.summary
    groups = list(dict.fromkeys(s["group"]))
    if reference is None:
        reference = groups[0]
    if reference not in groups:
        raise UserError(f"--reference: {reference!r} is not a compared group; allowed: {', '.join(groups)}")
    by_pair = {(p.stratum, p.first, p.second): p for p in c.pairwise}
    tally = {g: {"+": 0, "-": 0, "=": 0} for g in groups}
    rows, frame = [], []
    for stratum, ss in s.groupby("stratum", sort=False):
        cells = {r.group: r for r in ss.itertuples(index=False)}
        meds = {g: r.median for g, r in cells.items() if np.isfinite(r.median)}
        best = (min if c.lower_is_better else max)(meds, key=meds.get) if meds else None
        tex, rec = [tex_escape(stratum)], {"stratum": stratum}
        for g in groups:
            r = cells.get(g)
            if r is None:
                tex.append("--")
                rec[g] = ""
                continue
            body = _fmt_cell(r.median, r.IQR)
            body = f"\\mathbf{{{body}}}" if g == best else body
            mark = ""
            if g != reference and reference in cells:
                p = by_pair.get((stratum, g, reference)) or by_pair.get((stratum, reference, g))
                if p is not None and np.isfinite(p.p_holm):
                    g_better = (p.a12 > 0.5) if p.first == g else (p.a12 < 0.5)
                    mark = ("+" if g_better else "-") if p.p_holm < c.alpha else "="
                    tally[g][mark] += 1
            tex.append(f"${body}$" + (f"\\,{mark if mark != '-' else '$-$'}" if mark else ""))
            rec[g] = f"{r.median:.4g} ({r.IQR:.2g})" + (" *" if g == best else "") + (f" {mark}" if mark else "")
        rows.append(" & ".join(tex) + r" \\")
        frame.append(rec)
    foot = " & ".join(["+/$-$/="] + [("--" if g == reference else f"{t['+']}/{t['-']}/{t['=']}")
                                     for g, t in tally.items()]) + r" \\"
    frame.append({"stratum": "+/-/=", **{g: "" if g == reference else f"{t['+']}/{t['-']}/{t['=']}"
                                         for g, t in tally.items()}})
    tests = ", ".join(test_names(c)) or "no test"
    better = "lowest" if c.lower_is_better else "highest"
    caption = (f"{tex_escape(c.metric)}: median and IQR (subscript) per {tex_escape(', '.join(c.by))}; the {better} "
               f"median of each row in bold. +/$-$/= : significantly better / worse than / not different from "
               f"{tex_escape(reference)} at $\\alpha = {c.alpha:g}$ ({tex_escape(tests)}; Holm-adjusted).")
    lines = [r"\begin{table}[htbp]", r"\centering", f"\\caption{{{caption}}}",
             "\\label{tab:compare_median_iqr}", r"\scriptsize",
             f"\\begin{{tabular}}{{l{'c' * len(groups)}}}", r"\hline",
             " & ".join([tex_escape(", ".join(c.by))] + [tex_escape(g) for g in groups]) + r" \\", r"\hline",
             *rows, r"\hline", foot, r"\hline", r"\end{tabular}", r"\end{table}"]
    return "\n".join(lines) + "\n", pd.DataFrame(frame, columns=["stratum", *groups])


def summary_text(c: Comparison) -> list[str]:
    """A short generated account of the comparison, one paragraph per stratum (after autorank's report).
    Markdown: names from the data (strata, groups) go through ``md_text``, so none is live markup."""
    out = []
    nm = md_text
    fmt = lambda v: _g(v)  # noqa: E731
    for stratum, s in c.summary.groupby("stratum", sort=False):
        ch = c.choices.get(stratum)
        runs = s[~s["deterministic"]]
        med = runs.set_index("group")["median"]
        text = [f"**{nm(stratum)}**: {len(s)} groups"]
        if len(runs):
            n = sorted(set(runs["runs"]))
            text[0] += f" ({', '.join(map(str, n))} runs each" + (
                f"; {', '.join(map(nm, s[s['deterministic']]['group']))} deterministic)" if s["deterministic"].any() else ")")
        text[0] += "."
        if len(runs) == 0:
            text.append("Every group is deterministic (one run each): values only, no test.")
        if ch is not None:
            text.append(f"Tests: {ch.reason}.")
        for f in (f for f in c.friedman if f.stratum == stratum):
            sig = f.p < c.alpha
            order = sorted(f.mean_ranks, key=f.mean_ranks.get)
            text.append(f"The {f.test} over {len(f.blocks)} seeds {'rejects' if sig else 'does not reject'} that the "
                        f"{len(f.groups)} groups perform alike (p {fmt(f.p)}); best mean rank {nm(order[0])} "
                        f"({f.mean_ranks[order[0]]:.2f}), worst {nm(order[-1])} ({f.mean_ranks[order[-1]]:.2f}).")
            if sig:
                apart = [(a, b) for i, a in enumerate(f.groups) for b in f.groups[i + 1:]
                         if float(f.posthoc.loc[a, b]) < c.alpha]
                text.append(f"{f.posthoc_name} separates {len(apart)} of {len(f.groups) * (len(f.groups) - 1) // 2} "
                            "pairs" + (": " + ", ".join(f"{nm(a)} / {nm(b)}" for a, b in apart[:6]) +
                                       (" ..." if len(apart) > 6 else "") if apart else "") + ".")
        for p in (p for p in c.pairwise if p.stratum == stratum):
            if p.test.startswith("none"):
                continue
            if p.family == "pairwise" and any(f.stratum == stratum for f in c.friedman):
                continue  # the omnibus test and its post-hoc speak for the pairs
            better = p.first if p.a12 > 0.5 else p.second if p.a12 < 0.5 else None
            sig = np.isfinite(p.p_holm) and p.p_holm < c.alpha
            who = f"{nm(p.first)} vs {nm(p.second)}" + (" (deterministic)" if p.family == "baseline" else "")
            text.append(f"{who}: {p.test} p {fmt(p.p)}, Holm {fmt(p.p_holm)}: "
                        + (f"{nm(better)} is better" if sig and better else "no significant difference")
                        + f" (A12 {p.a12:.2f}, Cliff's delta {p.cliffs_delta:+.2f} "
                          f"{statistics.cliffs_magnitude(p.cliffs_delta)}).")
        if len(med):
            bestg = (med.idxmin() if c.lower_is_better else med.idxmax())
            text.append(f"Lowest median: {nm(bestg)} ({fmt(med[bestg])})." if c.lower_is_better else
                        f"Highest median: {nm(bestg)} ({fmt(med[bestg])}).")
        out.append(" ".join(text))
    return out


def write(c: Comparison, out: Path, draw: bool = True, reference: str | None = None) -> list[Path]:
    """tables/compare_*.{csv,md,tex}, figures/cd_*.{png,pdf} and COMPARE.md under ``out``; tables
    without rows are not written (and not shown). UserError (one line) when ``out`` cannot be written."""
    try:
        return _write(c, Path(out), draw, reference)
    except OSError as exc:
        raise UserError(f"--out {out}: cannot write there ({exc.strerror or type(exc).__name__}"
                        f"{f': {exc.filename}' if exc.filename else ''})") from None


def _write(c: Comparison, out: Path, draw: bool, reference: str | None) -> list[Path]:
    if out.exists() and not out.is_dir():
        raise UserError(f"--out {out}: exists and is not a directory")
    tdir = out / "tables"
    written = []
    ts = [t for t in tables(c) if len(t.frame)]
    tex, frame = latex_table(c, reference)
    jm = Table("compare_median_iqr", f"{c.metric}: median (IQR) per group, +/-/= against "
               f"{reference or list(dict.fromkeys(c.summary['group']))[0]}", frame)
    for t in ts + [jm]:
        written += list(write_table(t, tdir).values())
    (tdir / "compare_median_iqr.tex").write_text(tex, encoding="utf-8")
    figs = figures(c, out / "figures") if draw else []
    md = [f"# Comparison: {md_text(c.metric)} by {', '.join(c.by)}", "",
          f"Runs from: {', '.join(md_code(s) for s in c.sources)}. Generated by `motorde compare`."
          + (f" --by chosen: {md_text(c.by_reason)}." if c.by_reason else ""), "",
          "## Summary", "", *[line for para in summary_text(c) for line in (para, "")],
          *[line for t in ts + [jm] for line in (to_markdown(t), "")]]
    if c.skipped:
        md += ["## Not compared", "", *[f"- {md_text(s)}" for s in c.skipped], ""]
    if figs:
        md += ["## Critical-difference diagrams", ""]
        md += [f"![{p.stem}]({p.relative_to(out).as_posix()})\n" for p in figs]
    (out / "COMPARE.md").write_text("\n".join(md), encoding="utf-8")
    return written + [p.with_suffix(e) for p in figs for e in (".png", ".pdf")] + [out / "COMPARE.md"]


def _g(v: float) -> str:
    return "–" if v is None or (isinstance(v, float) and math.isnan(v)) else f"{v:.3g}"


def terminal_lines(c: Comparison) -> list[str]:
    """A plain-text summary that reads at 80 columns: one block per stratum."""
    lines = [f"{c.metric} by {', '.join(c.by)} ({'lower' if c.lower_is_better else 'higher'} is better)"
             + (f"; --by chosen: {c.by_reason}" if c.by_reason else "")]
    for stratum, s in c.summary.groupby("stratum", sort=False):
        lines += ["", f"[{stratum}]"]
        if stratum in c.choices:
            lines.append(f"  {c.choices[stratum].reason}")
        w = max(len(g) for g in s["group"]) + 1
        lines.append(f"  {'group'.ljust(w)}  {'runs':>4}  {'mean ± std':>19}  {'median':>9}  {'IQR':>9}  "
                     f"{'best':>9}  {'worst':>9}")
        for r in s.itertuples(index=False):
            ms = f"{_g(r.mean)} ± {_g(r.std)}" if np.isfinite(r.std) else _g(r.mean)
            name = str(r.group) + ("*" if r.deterministic else "")
            lines.append(f"  {name.ljust(w)}  {r.runs:>4}  {ms:>19}  {_g(r.median):>9}  {_g(r.IQR):>9}  "
                         f"{_g(r.best):>9}  {_g(r.worst):>9}")
        if s["deterministic"].any():
            lines.append("  * deterministic (one run): tested by a one-sample test against its value, "
                         "in a Holm family of its own")
        for p in (p for p in c.pairwise if p.stratum == stratum):
            if p.test.startswith("none"):
                lines.append(f"  {p.first} vs {p.second}: both deterministic, difference {_g(p.shift[0])}")
                continue
            if p.test in ("signed-rank", "one-sample signed-rank"):
                kind = f"{p.test}, {p.pairs or p.n_first} {'pairs' if p.pairs else 'runs'}, R+ {p.r_plus:g} R- {p.r_minus:g}"
            elif p.test in ("rank-sum", "Welch t"):
                kind = f"{p.test}, UNPAIRED: {p.why_unpaired}"
            else:
                kind = f"{p.test}, t {_g(p.statistic)}"
            fam = "Holm (baseline)" if p.family == "baseline" else "Holm"
            lines.append(f"  {p.first} vs {p.second}: p {_g(p.p)}, {fam} {_g(p.p_holm)}, "
                         f"A12 {p.a12:.2f} [{_g(p.a12_ci[0])}, {_g(p.a12_ci[1])}], delta {p.cliffs_delta:+.2f} "
                         f"({kind})")
        for f in (f for f in c.friedman if f.stratum == stratum):
            order = sorted(f.mean_ranks, key=f.mean_ranks.get)
            stat = f"chi2 {f.statistic:.3g}" if f.test == "Friedman" else f"F({f.df[0]}, {f.df[1]}) {f.statistic:.3g}"
            cd = f"; {f.posthoc_name} CD {f.critical_difference:.2f}" if f.test == "Friedman" else \
                f"; post-hoc {f.posthoc_name}"
            lines.append(f"  {f.test} over {len(f.blocks)} seeds: {stat}, p {_g(f.p)}{cd}; mean ranks: " +
                         ", ".join(f"{g} {f.mean_ranks[g]:.2f}" for g in order))
            if f.excluded:
                lines.append(f"  (left out of {f.test}: {', '.join(f.excluded)})")
    if c.skipped:
        lines += ["", *[f"note: {s}" for s in c.skipped]]
    return lines
