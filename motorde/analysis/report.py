"""`motorde stats`: assemble the report from the loaded results, the tables and the claims.

Output layout (``out``, default ``<results>/report``):
  REPORT.md, index.html        the same document (report_doc), Markdown and one self-contained page
  tables/<name>.{csv,md,tex}   every table
  figures/<name>.{png,pdf}     Figs 2-4, box plots, p_bar(t) vs p(t), sweep plots, CVT fronts
  claims.csv                   the DC-motor claims C1-C6 and the CVT claims, one layout
  figure_data.npz              the per-run arrays the figures drew (see results.ArrayCache)

The document leads with a one-line verdict per claim and the fidelity and data-quality
headlines; then the user's own experiments and sweeps; then the papers' tables, shown only for
experiments whose settings match the shipped paper config (else a note names the keys that
differ). Partial results are expected: missing experiments, variants and seeds are named,
diverged (inf) and faulty (NaN) runs are counted, and everything that can be computed still is.

Writing is safe: the report is built in a scratch folder beside ``out`` and moved in at the end.
Without an explicit ``out`` an existing report is only replaced when nothing it holds would be
lost (a fresh clone has no per-run arrays, but figure_data.npz redraws the same figures); else
UserError, unless ``force``.

By job: :mod:`~motorde.analysis.results` loads the runs, :mod:`~motorde.analysis.dc_tables`
builds the DC-motor tables and tests, :mod:`~motorde.families.cvt.report` the CVT ones,
:mod:`~motorde.analysis.html_report` renders index.html; this module writes the rest.
"""
from __future__ import annotations

import contextlib
import json
import os
import shutil
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pandas as pd

from motorde.analysis import sweeps as own_mod
from motorde.families.cvt.report import write_cvt_report
from motorde.analysis.dc_tables import (comparisons, data_quality, performance_tables, pvalue_check_table,
                                        wilcoxon_tables)
from motorde.analysis.fidelity import fidelity_table, score
from motorde.analysis.report_doc import Document, Figure, Section, write_markdown
from motorde.analysis.results import ArrayCache, Experiment, load_results, platform_note, platforms
from motorde.analysis.tables import Table, md_code, md_text, write_table
from motorde.core.errors import UserError
from motorde.core.loading import exists, is_dir, is_regular_file, load_json_file
from motorde.runner.store import atomic_write_bytes

# REPORT.md sits in results/report/; links to the docs are written for that place, so the report
# is the same file wherever --out puts it.
DOCS = "../../docs"
REASONS = {"DC": f"{DOCS}/reproduction.md#1-dc-motor-paper-headline-result",
           "DC-why": f"{DOCS}/reproduction.md#2-why-the-closed-loop-is-fragile-two-measured-facts",
           "CVT": f"{DOCS}/reproduction-cvt.md"}
CLAIM_EVIDENCE = {"C1": "table6_wilcoxon", "C2": "table7_wilcoxon", "C3": "table8_wilcoxon", "C4": "table8_wilcoxon",
                  "C5": "table2_exp1", "C6": "data_quality"}
CLAIM_COLUMNS = ["paper", "claim", "statement", "verdict", "ours", "in the paper", "evidence"]
MANAGED = ("REPORT.md", "index.html", "claims.csv", "figure_data.npz", "tables", "figures")
MANIFEST = ".motorde-report.json"  # the files the report wrote (the only ones it ever replaces or removes)
PAPER_DC = "DC-motor on-line controller tuning (IEEE Access 2017)"
PAPER_CVT = "CVT concurrent design (IJNME 2007)"


@dataclass
class ReportResult:
    out_dir: Path
    tables: list[Table]
    claims: list[dict]
    figures: list[Path]
    warnings: list[str]
    experiments: list[str]
    cvt_tables: list[Path] = field(default_factory=list)  # stems of tables/cvt_*.{csv,md,tex}
    document: Document | None = None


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


# --- the claims, one layout for both papers ----------------------------------------------------

def unify_claims(dc_rows: list[dict], cvt_rows: list[dict]) -> list[dict]:
    """DC rows {claim, statement, verdict, evidence, paper (the rule on the paper's numbers)} and
    CVT rows {claim, description, paper (its value), reproduced, verdict, evidence} as one layout."""
    out = []
    for r in dc_rows:
        out.append({"paper": "DC", "claim": r["claim"], "statement": r.get("statement", ""), "verdict": r["verdict"],
                    "ours": r.get("evidence", ""),
                    "in the paper": f"same test on the paper's numbers: {r['paper']}" if r.get("paper") else "",
                    "evidence": f"tables/{CLAIM_EVIDENCE[r['claim']]}.csv" if r["claim"] in CLAIM_EVIDENCE else ""})
    for r in cvt_rows:
        out.append({"paper": "CVT", "claim": r["claim"], "statement": r.get("description", r.get("statement", "")),
                    "verdict": r["verdict"], "ours": r.get("reproduced", ""), "in the paper": r.get("paper", ""),
                    "evidence": r.get("evidence", "")})
    return out


def _first_sentence(text: str, short: int = 120) -> str:
    """``text`` when short, else its first sentence (a summary line stays one line)."""
    text = str(text or "")
    cut = text.find(". ")
    return text if len(text) <= short or cut < 0 else text[:cut + 1]


# --- headlines ------------------------------------------------------------------------------------

def fidelity_headline(summaries: dict, dc_claims: list[dict]) -> str:
    """The fidelity score (analysis.fidelity) in one line."""
    sc = score(summaries, dc_claims)
    lr, n = sc["log_ratio"]
    if not np.isfinite(lr):  # fewer rows than a component needs (fidelity.MIN_ROWS): nothing to say
        return ""
    rho = ", ".join(f"Table {t[5:]} {r:+.2f}" for t, (r, m) in sc["spearman"].items() if np.isfinite(r))
    return (f"**Fidelity** (Tables 2-5, [score](#fidelity-score)): median |log(ours/paper)| of mean |e| {lr:.2f} "
            f"(a typical factor of {np.exp(lr):.2f} either way, {n} rows)"
            + (f"; Spearman rho of the variant order: {rho}" if rho else "")
            + f"; claims C1-C6: {sc['claims_reproduced']} reproduced, {sc['claims_partly']} partly, "
              f"{sc['claims_reversed']} reversed, {sc['claims_tested']} tested. "
              f"Why they differ: [docs/reproduction.md]({REASONS['DC']}).")


def quality_headline(dq: Table, what: str = "DC-motor runs") -> str:
    f = dq.frame
    if f.empty:
        return ""
    missing = int((f["expected"] - f["runs"]).clip(lower=0).sum())
    return (f"**Data quality**: {int(f['runs'].sum())} {what} in {f['experiment'].nunique()} experiment(s); "
            f"{int(f['diverged'].sum())} diverged, {int(f['faulty (NaN)'].sum())} faulty, {missing} configured "
            "run(s) missing ([data quality](#data-quality)).")


# --- orchestration ------------------------------------------------------------------------------

def build_report(results_dir: Path, out: Path | None = None, n_boot: int = 2000,
                 figures: bool = True, force: bool = False,
                 study_from: tuple[Path, Path, Path] | None = None) -> ReportResult:
    """The report of ``results_dir`` in ``out`` (default ``<results_dir>/report``).

    ``study_from`` = (default results, reading-study folder, fitted-reading results): where the
    reading study's sections come from when they are not under ``results_dir`` (the fitted
    reading's own report); by default ``<results_dir>/readings`` and ``<results_dir>/paper_fit``.

    Only the report's own files are written or removed in ``out``: those its manifest
    (``MANIFEST``) lists, or, for a report written before manifests, the ``MANAGED`` items of the
    default folder. A file there that the report did not write and would overwrite stops it
    (UserError) unless ``force``; anything else in ``out`` stays.
    """
    results_dir = Path(results_dir)
    out_dir = Path(out) if out is not None else results_dir / "report"
    if exists(out_dir) and not is_dir(out_dir):
        raise UserError(f"--out {out_dir}: exists and is not a directory")
    warnings: list[str] = []
    everything = load_results(results_dir, warnings)
    mixed = platform_note(pd.concat([e.runs for e in everything.values()], ignore_index=True, sort=False))
    if mixed:
        warnings.append(mixed)
    # the committed report's cache first: it is what a fresh clone has
    cache = ArrayCache([p for p in (results_dir / "report" / "figure_data.npz", out_dir / "figure_data.npz")
                        if is_regular_file(p)])
    for exp in everything.values():
        exp.cache = cache
    legacy = out_dir.resolve() == (results_dir / "report").resolve()  # the default folder: MANAGED is ours
    created = not exists(out_dir)
    try:
        out_dir.mkdir(parents=True, exist_ok=True)
        # the scratch folder sits inside out: the same filesystem (moves are renames), and nothing
        # is created beside it (--out . in a paper's folder must not write into the folder above)
        scratch = out_dir / f".motorde-report.building-{os.getpid()}"
        shutil.rmtree(scratch, ignore_errors=True)
        try:
            res = _build(results_dir, scratch, everything, warnings, n_boot, figures, cache, study_from)
            _move_in(scratch, out_dir, check_loss=out is None and not force, force=force, legacy=legacy)
        except BaseException:
            shutil.rmtree(scratch, ignore_errors=True)
            if created:
                with contextlib.suppress(OSError):
                    out_dir.rmdir()
            raise
        shutil.rmtree(scratch, ignore_errors=True)
    except OSError as exc:  # a read-only results folder, a full disk: one line, nothing half-written
        where = exc.filename or out_dir
        raise UserError(f"--out {out_dir}: cannot write the report ({exc.strerror or type(exc).__name__}: {where}); "
                        "write it elsewhere with --out DIR") from None
    res.out_dir = out_dir
    res.figures = [out_dir / p.relative_to(scratch) for p in res.figures]
    res.cvt_tables = [out_dir / p.relative_to(scratch) for p in res.cvt_tables]
    if res.document is not None:
        res.document.root = out_dir
    return res


def _files(folder: Path) -> set[str]:
    """The MANAGED files under ``folder`` (relative paths): a report written before manifests."""
    out = set()
    for item in MANAGED:
        p = folder / item
        if is_regular_file(p) and not p.is_symlink():
            out.add(item)
        elif is_dir(p) and not p.is_symlink():
            out |= {q.relative_to(folder).as_posix() for q in p.rglob("*") if q.is_file() and not q.is_symlink()}
    return out


def _all_files(folder: Path) -> set[str]:
    return {q.relative_to(folder).as_posix() for q in folder.rglob("*") if q.is_file() and not q.is_symlink()}


def _plain_relative(name) -> bool:
    """A manifest entry names a file below the report folder (never ``..``, never absolute)."""
    if not isinstance(name, str) or not name or name.startswith("/") or "\\" in name:
        return False
    parts = name.split("/")
    return all(p not in ("", ".", "..") for p in parts)


def owned_files(out_dir: Path, legacy: bool) -> set[str]:
    """The files of ``out_dir`` the report wrote: its manifest's, or (``legacy``: the default
    report folder of a version without manifests) the MANAGED files; only those that are there."""
    manifest = out_dir / MANIFEST
    if os.path.lexists(manifest):
        try:
            data = load_json_file(manifest, "report manifest")
        except UserError:
            data = None
        names = data.get("files") if isinstance(data, dict) else None
        listed = {n for n in names if _plain_relative(n)} if isinstance(names, list) else set()
        return {n for n in listed if is_regular_file(out_dir / n) and not (out_dir / n).is_symlink()}
    return _files(out_dir) if legacy else set()


def _move_in(scratch: Path, out_dir: Path, check_loss: bool, force: bool = False, legacy: bool = True) -> None:
    new = _all_files(scratch)
    owned = owned_files(out_dir, legacy) if is_dir(out_dir) else set()
    if check_loss and owned:
        lost = sorted(owned - new)
        if lost:
            raise UserError(f"stats: the new report would drop {len(lost)} file(s) of {out_dir} (e.g. {lost[0]}), "
                            "so it was left as it is; write the report elsewhere with --out DIR, or replace it "
                            "with --force")
    clash = sorted(n for n in new if n not in owned and os.path.lexists(out_dir / n))
    clash += sorted({"/".join(n.split("/")[:i]) for n in new for i in range(1, n.count("/") + 1)
                     if os.path.lexists(out_dir.joinpath(*n.split("/")[:i])) and not is_dir(out_dir.joinpath(*n.split("/")[:i]))})
    if os.path.lexists(out_dir / MANIFEST) and not is_regular_file(out_dir / MANIFEST):
        clash.append(MANIFEST)
    if clash and not force:
        raise UserError(f"stats: {out_dir} holds {len(clash)} file(s) the report would overwrite and did not write "
                        f"(e.g. {clash[0]}); they were left as they are; write the report elsewhere with --out DIR, "
                        "or overwrite them with --force")
    out_dir.mkdir(parents=True, exist_ok=True)
    for name in sorted(owned - new):  # the report's old files it does not write again; nothing else
        with contextlib.suppress(FileNotFoundError):
            (out_dir / name).unlink()
        _prune(out_dir, (out_dir / name).parent)
    for name in sorted(new):
        dest = out_dir / name
        dest.parent.mkdir(parents=True, exist_ok=True)
        if is_dir(dest) and not dest.is_symlink():
            shutil.rmtree(dest)  # only with --force: a folder where the report writes a file
        os.replace(scratch / name, dest)
    blob = json.dumps({"written_by": "motorde stats", "files": sorted(new)}, indent=1) + "\n"
    atomic_write_bytes(out_dir / MANIFEST, blob.encode())


def _prune(top: Path, folder: Path) -> None:
    """Remove ``folder`` and its parents up to ``top`` while they are empty."""
    while folder != top and top in folder.parents:
        try:
            folder.rmdir()
        except OSError:
            return
        folder = folder.parent


def _build(results_dir: Path, out_dir: Path, everything: dict[str, Experiment], warnings: list[str], n_boot: int,
           figures: bool, cache: ArrayCache, study_from: tuple[Path, Path, Path] | None = None) -> ReportResult:
    from motorde.analysis import claims as claims_mod
    from motorde.analysis import generic
    from motorde.analysis.html_report import write_html

    dc = {k: v for k, v in everything.items() if v.family == "dc_motor"}
    # experiments of a family without paper sections (family: online, a plugin's): the generic report
    gen = {k: v for k, v in everything.items() if generic.is_generic(v)}
    others = {k: v for k, v in everything.items() if v.family != "dc_motor"}
    matches = {k: v.paper_match() for k, v in dc.items()}
    paper = {k: v for k, v in dc.items() if matches[k][0]}
    user = {k: v for k, v in dc.items() if not matches[k][0] and not v.config.get("sweep_point")}
    user.update((k, v) for k, v in gen.items() if not v.config.get("sweep_point"))
    gen_metric = {k: generic.primary_metric(v) for k, v in gen.items()}
    tdir, fdir = out_dir / "tables", out_dir / "figures"
    tdir.mkdir(parents=True, exist_ok=True)
    fdir.mkdir(parents=True, exist_ok=True)

    dq = data_quality({**dc, **gen}, gen_metric)
    perf_all, summaries = performance_tables(paper)
    perf = [t for t in perf_all if t.name.split("_", 1)[1] in paper]
    comps = comparisons(paper, n_boot=n_boot)
    wil_all = wilcoxon_tables(comps)
    wil = [t for t, rows in zip(wil_all, comps.values()) if any(c.available for c in rows)]
    pcheck = pvalue_check_table() if wil else None
    dc_claims = claims_mod.evaluate(paper, summaries, comps) if paper else []
    cvt_files: list[Path] = []
    cvt_table_objs: list[Table] = []
    cvt_claims = write_cvt_report(results_dir, out_dir, written=cvt_files, warnings=warnings,
                                  experiments=everything, tables_out=cvt_table_objs) \
        if any(e.family == "cvt" or e.name.lower().startswith("cvt") for e in everything.values()) else []
    cvt_tables = [p for p in cvt_files if p.parent == tdir]
    claim_rows = unify_claims(dc_claims, [dict(r) for r in cvt_claims or []])
    claims_table = Table("claims", "Claims of the papers and their verdicts",
                         pd.DataFrame(claim_rows, columns=CLAIM_COLUMNS),
                         ["ours: what these runs give. in the paper: for C1-C6, the verdict the same test gives on "
                          "the paper's own printed numbers (Tables 2-8); for the CVT claims, what the paper reports. "
                          "evidence: the table or figure behind the verdict."])
    # your own experiments and sweeps: tables, tests across the points, LaTeX, a generated summary
    def own_analysis(name: str, members: list[Experiment]):
        exp = members[0]
        if exp.name not in gen:
            return own_mod.analyse(name, members, n_boot)
        metric = gen_metric[exp.name]
        lower = metric not in generic.family_info(exp).higher_is_better
        return own_mod.analyse(name, members, n_boot, metric, lower, unit="")

    sweeps_of = own_mod.sweep_groups({**dc, **gen})
    own = [a for a in ([own_analysis(n, [e]) for n, e in user.items()] +
                       [own_analysis(b, m) for b, m in sweeps_of.items()]) if a is not None]
    # every metric of a generic family per algorithm and variant, beside the primary one's summary
    gen_tables = {n: t for n, e in gen.items() if not e.config.get("sweep_point")
                  for t in [generic.metrics_table(n, e)] if t is not None}
    for a in own:
        if a.name in gen_tables:
            a.tables.insert(1, gen_tables[a.name])
    own_tables = [t for a in own for t in a.tables]
    bench = benchmark_tables(others)
    fid = [fidelity_table(summaries, dc_claims)] if paper else []
    from motorde.study.sections import report_sections  # the reading study's outputs, when present
    study = report_sections(results_dir, out_dir) if study_from is None else \
        report_sections(study_from[0], out_dir, study_from[1], study_from[2])
    from motorde.analysis.sections import build_sections  # the plugins' report sections

    extra = build_sections(everything, fdir, warnings)
    tables = [dq, *perf, *wil, *([pcheck] if pcheck else []), *fid, *own_tables, *bench, claims_table,
              *(t for sec in study for t in sec.tables), *(t for sec in extra for t in _all_tables(sec))]
    for t in tables:
        write_table(t, tdir)
    for a in own:
        for tname, tex in a.latex.items():  # the jMetalPy-style table replaces the plain .tex
            (tdir / f"{tname}.tex").write_text(tex, encoding="utf-8")
    claims_table.frame.to_csv(out_dir / "claims.csv", index=False)

    fig_paths: list[Path] = []
    sweep_figs: dict[str, list[Path]] = {}
    if figures:
        from motorde.analysis import figures as figs
        fig_paths = figs.all_figures(paper, fdir, warnings)
        for name in gen:
            if not gen[name].config.get("sweep_point"):
                arrays = generic.array_figures(name, gen[name], fdir)
                sweep_figs.setdefault(name, []).extend(p for p in arrays if p.suffix == ".png")
                fig_paths += arrays
        for base, members in sweeps_of.items():
            if any(m.name in gen and gen_metric[m.name] != "mean_abs_error" for m in members):
                continue  # the sweep figures draw the per-run mean |e|
            for stem, make in ((f"sweep_{base}", figs.make_sweep), (f"sweep_{base}_heatmap", figs.make_sweep_heatmap)):
                fig = make(base, members)
                if fig is not None:
                    paths = figs.save(fig, fdir, stem)
                    sweep_figs.setdefault(base, []).append(paths[0])
                    fig_paths += paths
    # the CVT figures are drawn by the CVT report whether or not the DC-motor figures are wanted
    fig_paths += [p.with_suffix(ext) for p in cvt_files if p.parent == fdir for ext in (".png", ".pdf")]
    cache.write(out_dir / "figure_data.npz")

    n_div = int(dq.frame["diverged"].sum()) if not dq.frame.empty else 0
    if n_div:
        warnings.append(f"{n_div} diverged run(s) (see data_quality)")
    for name, (ok, why) in matches.items():
        if not ok and name in ("exp1", "exp2", "exp3", "exp4"):
            warnings.append(f"{name}: not compared with the paper: {why}")
    fig_paths += [f.path.with_suffix(ext) for sec in study for f in sec.figures for ext in (".png", ".pdf")
                  if f.path.with_suffix(ext).is_file()]
    fig_paths += [f.path.with_suffix(ext) for sec in extra for f in _all_figures(sec) for ext in (".png", ".pdf")
                  if f.path.with_suffix(ext).is_file()]
    doc = _document(results_dir, out_dir, everything, dq, perf, wil, pcheck, own, sweep_figs,
                    bench, claims_table, fig_paths, warnings, cvt_table_objs, matches, paper, summaries, dc_claims,
                    fid, study, extra)
    write_markdown(doc, out_dir / "REPORT.md")
    write_html(doc, out_dir / "index.html")
    return ReportResult(out_dir, tables, claim_rows, fig_paths, warnings, list(dc), cvt_tables, doc)


def _all_tables(sec: Section) -> list[Table]:
    return [*sec.tables, *(t for child in sec.children for t in _all_tables(child))]


def _all_figures(sec: Section) -> list[Figure]:
    return [*sec.figures, *(f for child in sec.children for f in _all_figures(child))]


def _provenance(experiments: dict[str, Experiment]) -> list[str]:
    lines = []
    for name, exp in experiments.items():
        df = exp.runs
        bits = [f"{len(df)} run(s) from {exp.source}"]
        for col in ("git_commit", "config_hash", "motorde_version", "platform"):
            if col in df:
                vals = sorted(set(str(v) for v in df[col].dropna()))
                bits.append(f"{col} {', '.join(md_text(v) for v in vals[:3])}{' …' if len(vals) > 3 else ''}")
        lo, hi = exp.u_bounds()
        if np.isfinite(lo):
            clip = (exp.config.get("plant", {}) or {}).get("clip_u")
            bits.append(f"u bounds [{lo:g}, {hi:g}] V, clip_u {clip}")
        tf = (exp.config.get("plant", {}) or {}).get("t_final")
        if tf is not None:
            bits.append(f"t_final {tf:g} s")
        lines.append(f"- **{md_text(name)}**: " + "; ".join(bits))
    table = platforms(pd.concat([e.runs for e in experiments.values()], ignore_index=True, sort=False))
    for r in table.itertuples():
        lines.append(f"- platform **{md_text(r.platform)}** ({r.runs} run(s)): {md_text(r.cpu_isa)}, BLAS "
                     f"{md_text(r.blas_core)}, numpy {md_text(r.numpy_version)}, scipy {md_text(r.scipy_version)}, "
                     f"numba {md_text(r.numba_version)}")
    return lines


def _figs(paths: list[Path], prefix: tuple[str, ...]) -> list[Figure]:
    return [Figure(p) for p in paths if p.suffix == ".png" and p.stem.startswith(prefix)]


def _document(results_dir, out_dir, experiments, dq, perf, wil, pcheck, own_analyses, sweep_figs, bench,
              claims_table, fig_paths, warnings, cvt_table_objs, matches, paper, summaries, dc_claims,
              fid, study=(), extra=()) -> Document:
    cvt_tables = cvt_table_objs
    from motorde.analysis.generic import is_generic

    has_dc = any(e.family == "dc_motor" or is_generic(e) for e in experiments.values())
    papers = [n for present, n in ((bool(paper), PAPER_DC), (bool(cvt_tables), PAPER_CVT)) if present]
    title = "Reproduction report" + (f": {'; '.join(papers)}" if papers else "")

    # the folder's name, not its path: the same runs give the same report wherever they sit
    summary = [f"Results: {md_code(Path(results_dir).name + '/')}. Generated by `motorde stats`. Definitions: "
               "`docs/statistics.md`."]
    for r in claims_table.frame.to_dict("records"):
        ours = _first_sentence(r["ours"])
        summary.append(f"- **{r['claim']}** ({r['paper']}) {r['verdict']}: {r['statement'].rstrip('.')}."
                       + (f" Ours: {ours}" if ours else ""))
    if not len(claims_table.frame):
        summary.append("- No claim of either paper is tested by these results (no experiment matches a shipped "
                       "paper config).")
    # the runs data quality counts: the DC motor's alone keep the words of the committed report
    counted = "DC-motor runs" if not any(is_generic(e) for e in experiments.values()) else "runs"
    for line in (fidelity_headline(summaries, dc_claims) if paper else "",
                 quality_headline(dq, counted) if has_dc else ""):
        if line:
            summary.append(line)
    if cvt_tables:
        summary.append(f"CVT readings and calibration: [docs/reproduction-cvt.md]({REASONS['CVT']}).")
    own = [a.name for a in own_analyses]
    if study:
        summary.append("Reading robustness and the fitted reading of the reading study: "
                       + ", ".join(f"[{sec.title.lower()}](#{sec.anchor})" for sec in study) + ".")
    if own:
        summary.append(f"Your own experiments and sweeps: {', '.join(md_code(n) for n in own)} "
                       "([below](#your-experiments-and-sweeps)).")
    sections = [Section("Summary", summary)]
    if warnings:
        sections.append(Section("Warnings", [f"- {md_text(w)}" for w in warnings]))

    if own:
        mine = Section("Your experiments and sweeps", ["Experiments whose settings are not a shipped paper config; "
                                                        "no paper values are shown for them. Tests and definitions: "
                                                        "`docs/statistics.md` (`motorde compare`)."])
        for a in own_analyses:
            if not a.keys:
                why = matches.get(a.name, (False, ""))[1]
                exp = experiments.get(a.name)
                fam = [f"Family {md_code(exp.family)}: the summary of its primary metric, every metric it names, "
                       "the variants compared, and one figure per time series its runs store (the first seed of "
                       f"each variant; one run's: {md_code('motorde plot RESULTS --run RUN_ID')})."] \
                    if exp is not None and is_generic(exp) else []
                mine.children.append(Section(a.name, ([f"Not a paper configuration: {md_text(why)}."] if why else [])
                                             + fam + a.text, a.tables,
                                             [Figure(p) for p in sweep_figs.get(a.name, [])]))
                continue
            figs_ = [Figure(p) for p in sweep_figs.get(a.name, [])]
            text = [f"Swept: {', '.join(md_code(k) for k in a.keys)}. Per sweep point, algorithm and variant: mean ± "
                    "std, median and IQR of the per-run mean |e|; then the sweep points compared per variant."]
            if len(a.keys) > 1:
                text.append("The box plots have a row per swept key and a panel per value of the next key, so the "
                            "interaction shows; the heat map gives the mean over the two keys"
                            + (f", pooled over {', '.join(md_code(k) for k in a.keys[2:])} (said on the figure)"
                               if len(a.keys) > 2 else "") + ".")
            mine.children.append(Section(f"Sweep {a.name}", text + a.text, a.tables, figs_))
        sections.append(mine)

    if len(claims_table.frame):
        sections.append(Section("Claims", [], [claims_table]))

    if has_dc:
        sections.append(Section("Data quality", [], [dq]))
    if paper:
        dcsec = Section(f"{PAPER_DC}: Tables 2-8",
                        [f"Why our values differ from the paper's: [docs/reproduction.md]({REASONS['DC']}), "
                         f"[the fragile closed loop]({REASONS['DC-why']})."])
        shown = {t.name.split("_", 1)[1] for t in perf}
        notes = [f"- {n}: {md_text(why)}" for n, (ok, why) in matches.items()
                 if not ok and n in ("exp1", "exp2", "exp3", "exp4")]
        missing = [n for n in ("exp1", "exp2", "exp3", "exp4") if n not in shown and n not in matches]
        if missing:
            notes.append(f"- not in these results: {', '.join(missing)}")
        if notes:
            dcsec.text += ["Experiments not compared with the paper:", *notes]
        if fid:
            dcsec.children.append(Section("Fidelity score", [], fid))
        dcsec.children.append(Section("Tables 2-5: performance beside the paper", [], perf))
        if wil:
            dcsec.children.append(Section("Tables 6-8: Wilcoxon signed-rank tests", [], wil))
        if pcheck is not None:
            dcsec.children.append(Section("The paper's p-values recomputed", [], [pcheck]))
        dcsec.children.append(Section("DC-motor figures", [], [], _figs(fig_paths, ("fig", "boxplots", "parameters"))))
        sections.append(dcsec)
    if cvt_tables:
        order = ["cvt_table_I", "cvt_table_II", "cvt_table_III", "cvt_table_IV"]  # the paper's order first
        cvt = Section(f"{PAPER_CVT}: Tables I-IV", [f"Definitions and readings: [docs/reproduction-cvt.md]({REASONS['CVT']})."])
        cvt.tables = sorted(cvt_table_objs, key=lambda t: (order.index(t.name) if t.name in order else len(order),
                                                           t.name))
        cvt.children.append(Section("CVT figures", [], [], _figs(fig_paths, ("cvt",))))
        sections.append(cvt)
    if bench:
        sections.append(Section("Optimiser benchmarks", ["ZDT1-3, TNK and SRN: hypervolume and IGD over seeds."], bench))
    sections += study  # the reading study (docs/readings.md): claim robustness, the fitted reading
    sections += extra  # the plugins' sections (motorde.register_section)
    sections.append(Section("Provenance", _provenance(experiments)))
    if not fig_paths:
        sections.append(Section("Figures", ["No figures were produced."]))
    sections.append(Section("Files", ["Every table is in `tables/` as `.csv`, `.md` and `.tex`; the claims also in "
                                      "`claims.csv`; `index.html` is this report as one page."]))
    return Document(title, sections, out_dir)

