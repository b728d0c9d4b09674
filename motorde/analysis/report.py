"""`motorde stats`: assemble the report from the loaded results, the tables and the claims.

Output layout (``out``, default ``<results>/report``):
  tables/<name>.{csv,md,tex}   Tables 2-8 beside the paper, data quality, p-value check, claims
  figures/<name>.{png,pdf}     Figs 2-4, box plots, p_bar(t) vs p(t)
  claims.csv                   C1-C6 (+ the CVT claims when there are CVT results)
  REPORT.md                    everything pulled together

Partial results are expected: missing experiments, variants and seeds are named, diverged (inf)
and faulty (NaN) runs are counted, and everything that can be computed still is.

By job: :mod:`~motorde.analysis.results` loads the runs, :mod:`~motorde.analysis.dc_tables`
builds the DC-motor tables and tests, :mod:`~motorde.analysis.cvt_report` the CVT ones; this
module writes them, the claims and REPORT.md.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from motorde.analysis.cvt_report import write_cvt_report
from motorde.analysis.dc_tables import (comparisons, data_quality, performance_tables, pvalue_check_table,
                                        sweep_tables, wilcoxon_tables)
from motorde.analysis.fidelity import fidelity_table
from motorde.analysis.results import Experiment, load_results
from motorde.analysis.tables import Table, to_markdown, write_table
from motorde.core.errors import UserError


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
    if not any("cvt" in e.family.lower() or e.name.lower().startswith("cvt") for e in experiments.values()):
        return []
    rows = write_cvt_report(results_dir, out_dir, written=written, warnings=warnings)
    return [dict(r) for r in (rows or [])]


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
    fid = [fidelity_table(summaries, claim_rows)] if experiments else []
    tables = [dq, *perf, *wil, pcheck, *sweep_tables(experiments), *benchmark_tables(others), claims_table, *fid]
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
    if "fidelity" in by:
        md += ["## Fidelity score", "", to_markdown(by["fidelity"], heading=False), ""]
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
