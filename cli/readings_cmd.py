"""`motorde readings STUDY`: the reading-robustness study (screening, follow-up, fitted reading).

Phases, each resuming from the runs already stored (the runner caches by run key):

  1. the default reading and the screening design (Plackett-Burman or fractional factorial);
  2. main effects on the screening points, then each block's full factorial on its
     ``followup.factors`` factors with the largest standardised effects on the protocol's fit
     responses (an exploratory block: on its own responses), the fitted blocks' other factors at
     their better fit level (``followup.others: best``) or at the default
     (``study.scoring.followup_plan``);
  3. design.csv (with the protocol's hash), protocol.json, effects.csv (+ main_effects.png/.pdf)
     and claim_robustness.csv in the study's out;
  4. the fitted reading: the point of a fitted block (or the baseline) with the lowest Tables 2-3
     fit loss, written as the overlay ``fit.reading``, run at ``fit.seeds`` seeds into
     ``fit.out/<experiment>/``, reported in ``fit.report`` and compared with the default reading's
     results, every row marked fit or hold-out.
"""
from __future__ import annotations

import json
import signal
from pathlib import Path
from typing import TYPE_CHECKING, Callable, Optional

import typer
from rich.console import Console

from motorde.core.errors import UserError
from motorde_cli.errors import print_error

if TYPE_CHECKING:  # pandas is imported where a frame is made: every `motorde` command imports this module
    import pandas as pd

err = Console(stderr=True)
PHASES = ("screening", "followup", "fit")


def _say(msg: str) -> None:
    err.print(msg, highlight=False, markup=False, soft_wrap=True)


def design_rows(study, points, scores: dict[str, dict]) -> pd.DataFrame:
    import pandas as pd

    rows = []
    for p in points:
        levels = p.levels(study)
        rows.append({"point": p.id, "phase": p.phase, "block": p.block, "protocol": study.protocol_hash,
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
    import pandas as pd  # here, not at the top: every `motorde` command imports this module

    from motorde.study import scoring as ana
    from motorde.study import design as exr

    study = exr.load_study(study_path)
    fitted = ana.check_protocol(study)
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
        # the protocol's rule: fitted blocks ranked on the fit responses only (no hold-out response read)
        tops, fixed = ana.followup_plan(design, eff, groups, study.protocol, fitted, study.followup_factors,
                                        study.followup_others)
        fpts = []
        for b in groups:
            fpts += exr.followup_points(study, tops[b], fixed[b], b)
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
    (out / "protocol.json").write_text(json.dumps({"hash": study.protocol_hash, "fitted_blocks": fitted,
                                                   "protocol": study.protocol}, indent=1) + "\n", encoding="utf-8")
    rob = ana.claim_robustness(design, factors, labels, expected=ana.ALL_CLAIMS, blocks=groups,
                               block_exps=ana.block_experiments(study))
    rob.to_csv(out / "claim_robustness.csv", index=False)
    (out / "summary.md").write_text(ana.summary_markdown(design, eff, rob, factors), encoding="utf-8")
    written["summary"] = out / "summary.md"
    written.update(design=out / "design.csv", effects=out / "effects.csv", claim_robustness=out / "claim_robustness.csv",
                   protocol=out / "protocol.json",
                   figure=ana.effects_figure(eff, out / "main_effects", "screening",
                                             ana.figure_responses(study.protocol),
                                             labels=ana.factor_labels(design, factors)))
    say(f"wrote {out / 'design.csv'} ({len(design)} points), effects.csv, main_effects.png, claim_robustness.csv")
    if until != "fit":
        return written

    best = ana.choose_fit(design, fitted)
    coded = {f.name: int(best[f"code_{f.name}"]) for f in study.factors}
    values = exr.overlay_values(study, coded)
    about = (f"The reading of the design point {best['point']} ({best['phase']}) of {study.path}, the lowest "
             f"fit loss on Tables 2 and 3 (mean, std, best, worst, mean_nds): {float(best['fit_loss']):.4g}, "
             f"under protocol {study.protocol_hash} (docs/readings.md): the follow-up factors were ranked and this "
             "point chosen on the fit responses alone. Generated by `motorde readings`; not the default "
             "(configs/exp*.yaml stay the literal reading). Tables 4-5, 6-8, the claims and the figures were not "
             "fitted and entered no choice: they are its hold-out.")
    written["reading"] = exr.write_overlay(study, values, about)
    say(f"fit: point {best['point']} (fit loss {float(best['fit_loss']):.4g}) -> {study.fit_reading}; "
        f"running it at {study.fit_seeds} seeds into {study.fit_out}")
    from motorde.runner.config import flatten
    from motorde.runner.runner import run_points

    rep = run_points({**exec_cfg, "experiment": "paper_fit", "out": str(study.fit_out)},
                     exr.fit_configs(study, flatten(values)), progress=progress)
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
    jobs: Optional[int] = typer.Option(None, "--jobs", help="Parallel workers, in [1, 4096] (-1: all cores, the "
                                       "default)."),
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

        from motorde.study.scoring import check_protocol

        try:
            loaded = exr.load_study(study)
            fitted = check_protocol(loaded)
            counts = exr.plan_counts(loaded)
        except UserError as exc:
            print_error(err, str(exc))
            raise typer.Exit(2)
        groups = exr.blocks(loaded)
        typer.echo(f"protocol {loaded.protocol_hash}: blocks " + ", ".join(
            f"{b} ({len(n)} factor{'s' * (len(n) > 1)}, {'fitted' if b in fitted else 'exploratory'})"
            for b, n in groups.items()))
        for phase, per in counts.items():
            typer.echo(f"{phase}: {sum(per.values())} runs (" + ", ".join(f"{e} {n}" for e, n in per.items()) + ")")
        return
    from motorde_cli.progress import BatchProgress

    bar = BatchProgress(err, "readings", quiet=quiet, transient=True, eta=False)
    with bar as progress:
        signals: list[int] = []

        def _terminate(signum, frame):
            signals.append(signum)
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
            raise typer.Exit(exc.exit_code)
        except KeyboardInterrupt:  # between the study's batches (scoring, tables): every run is stored
            bar.stop()
            _say("interrupted between batches; every finished run is kept. Run the same command again to resume.")
            raise typer.Exit(128 + (signals[-1] if signals else signal.SIGINT))
        finally:
            signal.signal(signal.SIGTERM, previous)
    for name, path in written.items():
        _say(f"{name}: {path}")
