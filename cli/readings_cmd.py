"""`motorde readings STUDY`: the reading-robustness study (screening, follow-up, fitted reading).

Phases, each resuming from the runs already stored (the runner caches by run key):

  1. the default reading and the screening design (Plackett-Burman or fractional factorial);
  2. main effects on the screening points, then the full factorial on the ``followup.factors``
     factors with the largest standardised effects, the others at their better fit level
     (``followup.others: best``) or at the default;
  3. design.csv, effects.csv (+ main_effects.png/.pdf) and claim_robustness.csv in the study's out;
  4. the fitted reading: the point with the lowest Tables 2-3 fit loss, written as the overlay
     ``fit.reading``, run at ``fit.seeds`` seeds into ``fit.out/<experiment>/``, reported in
     ``fit.report`` and compared with the default reading's results.
"""
from __future__ import annotations

import signal
from pathlib import Path
from typing import Callable, Optional

import pandas as pd
import typer
from rich.console import Console

from motorde.core.errors import UserError
from motorde_cli.errors import print_error

err = Console(stderr=True)
PHASES = ("screening", "followup", "fit")
# responses that rank the factors for the follow-up; in each block only the ones that vary count
RANK_BY = ["fit_loss", "fid_log_mean", "stat_C1", "stat_C2", "stat_C3", "stat_C4", "stat_C5", "stat_C6", "stat_D1"]


def _say(msg: str) -> None:
    err.print(msg, highlight=False, markup=False, soft_wrap=True)


def design_rows(study, points, scores: dict[str, dict]) -> pd.DataFrame:
    rows = []
    for p in points:
        levels = p.levels(study)
        rows.append({"point": p.id, "phase": p.phase, "block": p.block,
                     "seeds": " ".join(f"{e}={n}" for e, n in p.seeds.items()), **levels,
                     **{f"code_{f.name}": p.coded[f.name] for f in study.factors}, **scores[p.id]})
    return pd.DataFrame(rows)


def score_points(study, points, cvt_cache: dict | None = None) -> dict[str, dict]:
    from motorde.study.scoring import score_point
    from motorde.study.design import point_dir

    return {p.id: score_point(point_dir(study, p), seeds=p.seeds, cvt_cache=cvt_cache) for p in points}


def run_study(study_path: Path, *, jobs: Optional[int] = None, backend: Optional[str] = None,
              scheduler: Optional[str] = None, until: str = "fit", default_results: Path = Path("results"),
              progress: Callable[[int, int, str], None] | None = None, say: Callable[[str], None] = _say) -> dict:
    """The whole study (see the module docstring); returns the paths written. Raises UserError on
    bad input, BatchInterrupted on Ctrl-C (finished runs are kept: run again to resume)."""
    from motorde.study import scoring as ana
    from motorde.study import design as exr

    study = exr.load_study(study_path)
    exec_cfg = exr.execution(study, jobs, backend, scheduler)
    factors = [f.name for f in study.factors]
    labels = {f.name: f.labels for f in study.factors}
    written: dict[str, Path] = {}

    pts = [exr.baseline_point(study)] + exr.screening_points(study)
    groups = exr.blocks(study)
    say(f"screening: {len(pts) - 1} points ({', '.join(f'{b}: {len(n)} factors' for b, n in groups.items())}; "
        f"{study.design}) plus the default reading; seeds " + ", ".join(f"{e} {n}" for e, n in study.seeds.items()))
    rep = exr.run_design(study, pts, exec_cfg, progress=progress)
    say(f"screening: {rep.executed} run(s) executed, {rep.skipped} cached ({rep.wall_seconds:.1f} s)")
    cvt_cache: dict = {}
    scores = score_points(study, pts, cvt_cache)
    design = design_rows(study, pts, scores)
    responses = ana.responses_of(design)

    def block_effects(d: pd.DataFrame, phase: str, names_of: dict[str, list[str]]) -> pd.DataFrame:
        parts = [ana.main_effects(d[d["block"] == b], names, responses, phase=phase) for b, names in names_of.items()]
        return pd.concat(parts, ignore_index=True)

    eff = block_effects(design, "screening", groups)
    if until != "screening":
        tops: dict[str, list[str]] = {}
        fpts = []
        for b, names in groups.items():
            scr = design[(design["phase"] == "screening") & (design["block"] == b)]
            e_b = eff[eff["factor"].isin(names)]
            tops[b] = ana.rank_factors(e_b, scr, [r for r in RANK_BY if r in responses])[:study.followup_factors]
            others = ana.better_levels(e_b) if study.followup_others == "best" else {}
            fpts += exr.followup_points(study, tops[b], others, b)
        say("follow-up: full factorials on " + "; ".join(f"{b}: {', '.join(t)}" for b, t in tops.items())
            + f" ({len(fpts)} points)")
        rep = exr.run_design(study, fpts, exec_cfg, progress=progress)
        say(f"follow-up: {rep.executed} run(s) executed, {rep.skipped} cached ({rep.wall_seconds:.1f} s)")
        scores.update(score_points(study, fpts, cvt_cache))
        pts += fpts
        design = design_rows(study, pts, scores)
        eff = pd.concat([eff, block_effects(design, "followup", tops)], ignore_index=True)
    out = study.out
    out.mkdir(parents=True, exist_ok=True)
    design.to_csv(out / "design.csv", index=False)
    eff.to_csv(out / "effects.csv", index=False)
    rob = ana.claim_robustness(design, factors, labels, expected=ana.ALL_CLAIMS, blocks=groups)
    rob.to_csv(out / "claim_robustness.csv", index=False)
    (out / "summary.md").write_text(ana.summary_markdown(design, eff, rob, factors), encoding="utf-8")
    written["summary"] = out / "summary.md"
    written.update(design=out / "design.csv", effects=out / "effects.csv", claim_robustness=out / "claim_robustness.csv",
                   figure=ana.effects_figure(eff, out / "main_effects", "screening",
                                             labels=ana.factor_labels(design, factors)))
    say(f"wrote {out / 'design.csv'} ({len(design)} points), effects.csv, main_effects.png, claim_robustness.csv")
    if until != "fit":
        return written

    best = ana.choose_fit(design)
    coded = {f.name: int(best[f"code_{f.name}"]) for f in study.factors}
    values = exr.overlay_values(study, coded)
    about = (f"The reading of the design point {best['point']} ({best['phase']}) of {study.path}, the lowest "
             f"fit loss on Tables 2 and 3 (mean, std, best, worst, mean_nds): {float(best['fit_loss']):.4g}. "
             "Generated by `motorde readings`; not the default (configs/exp*.yaml stay the literal reading). "
             "Tables 4-5, 6-8, the claims and the figures were not fitted: they are its hold-out.")
    written["reading"] = exr.write_overlay(study, values, about)
    say(f"fit: point {best['point']} (fit loss {float(best['fit_loss']):.4g}) -> {study.fit_reading}; "
        f"running it at {study.fit_seeds} seeds into {study.fit_out}")
    from motorde.runner.runner import run_points

    rep = run_points({**exec_cfg, "experiment": "paper_fit", "out": str(study.fit_out)},
                     exr.fit_configs(study, exr.flatten(values)), progress=progress)
    say(f"fit: {rep.executed} run(s) executed, {rep.skipped} cached ({rep.wall_seconds:.1f} s)")
    from motorde.analysis.report import build_report

    # the fitted reading's own report, with the study's sections (claim robustness, fitted vs default)
    has_default = ana.has_dc_runs(Path(default_results))
    res = build_report(study.fit_out, study.fit_report,
                       study_from=(Path(default_results), study.out, study.fit_out) if has_default else None)
    written["report"] = study.fit_report / "REPORT.md"
    # the report already scored both readings for its fitted-versus-default section: write that table
    # (scoring a reading loads and tests all its runs, so it is not done twice)
    cmp_ = next((t.frame for t in res.tables if t.name == "fit_vs_default"), None)
    if cmp_ is not None:
        cmp_.to_csv(study.fit_report / "fit_vs_default.csv", index=False)
        written["comparison"] = study.fit_report / "fit_vs_default.csv"
    return written


def readings(
    study: Path = typer.Argument(..., help="Study file (configs/readings/study.yaml)."),
    jobs: Optional[int] = typer.Option(None, "--jobs", help="Parallel workers (-1: all cores, the default)."),
    backend: Optional[str] = typer.Option(None, "--backend", help="joblib backend: loky, threading, sequential, dask."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address (backend dask)."),
    until: str = typer.Option("fit", "--until", help="Last phase to run: screening, followup or fit."),
    default_results: Path = typer.Option(Path("results"), "--default-results",
                                         help="Results of the default reading, for the fitted-vs-default table."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
    plan: bool = typer.Option(False, "--plan", help="Print the number of runs per phase and experiment; run nothing."),
) -> None:
    """The reading-robustness study: screening design, follow-up factorial, fitted reading.

    Every run is cached by its run key: after Ctrl-C, the same command resumes."""
    from motorde.runner.runner import BatchInterrupted

    if until not in PHASES:
        print_error(err, f"--until: {until!r} is not valid; allowed: {', '.join(PHASES)}")
        raise typer.Exit(2)
    if plan:
        from motorde.study import design as exr

        try:
            counts = exr.plan_counts(exr.load_study(study))
        except UserError as exc:
            print_error(err, str(exc))
            raise typer.Exit(2)
        for phase, per in counts.items():
            typer.echo(f"{phase}: {sum(per.values())} runs (" + ", ".join(f"{e} {n}" for e, n in per.items()) + ")")
        return
    from motorde_cli.progress import BatchProgress

    bar = BatchProgress(err, "readings", quiet=quiet, transient=True, eta=False)
    with bar as progress:
        def _terminate(signum, frame):
            raise KeyboardInterrupt

        previous = signal.signal(signal.SIGTERM, _terminate)
        try:
            written = run_study(study, jobs=jobs, backend=backend, scheduler=scheduler, until=until,
                                default_results=default_results, progress=progress,
                                say=(lambda m: None) if quiet else _say)
        except UserError as exc:
            bar.stop()
            print_error(err, str(exc))
            raise typer.Exit(2)
        except BatchInterrupted as exc:
            bar.stop()
            _say(f"interrupted: {exc.report.executed} run(s) finished in this batch and kept. "
                 "Run the same command again to resume.")
            raise typer.Exit(130)
        finally:
            signal.signal(signal.SIGTERM, previous)
    for name, path in written.items():
        _say(f"{name}: {path}")
