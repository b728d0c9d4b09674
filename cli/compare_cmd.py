"""`motorde compare RESULTS... --by experiment|variant|point --metric COLUMN [filters] [--out DIR]`."""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer
from rich.console import Console

from motorde.core.errors import UserError
from motorde_cli import complete
from motorde_cli.errors import check_range, print_error
from motorde_cli.stats_cmd import MAX_BOOT, MIN_BOOT

err = Console(stderr=True)


def compare(
    results: List[Path] = typer.Argument(..., metavar="RESULTS", help="Results folders holding <experiment>/runs.csv."),
    by: str = typer.Option("auto", "--by", metavar="FIELD", autocompletion=complete.by,
                           help="What to compare: experiment, variant or point (comma-separated to combine); auto: "
                                "experiments when several are selected, the points of one sweep, else variants."),
    metric: str = typer.Option("mean_abs_error", "--metric", metavar="COLUMN", help="Any numeric runs.csv column."),
    higher_is_better: bool = typer.Option(False, "--higher-is-better",
                                          help="The metric is better when larger (e.g. hypervolume)."),
    experiment: Optional[List[str]] = typer.Option(None, "--experiment", metavar="NAME", autocompletion=complete.experiments,
                                                   help="Only this experiment (repeatable)."),
    algorithm: Optional[List[str]] = typer.Option(None, "--algorithm", metavar="NAME", autocompletion=complete.algorithms,
                                                  help="Only this algorithm (repeatable)."),
    variant: Optional[List[str]] = typer.Option(None, "--variant", metavar="NAME", help="Only this variant (repeatable).",
                                                autocompletion=complete.variants),
    point: Optional[List[str]] = typer.Option(None, "--point", metavar="LABEL",
                                              help="Only this sweep point, e.g. controller.u_max=30.0 (repeatable)."),
    posthoc: str = typer.Option("nemenyi", "--posthoc", metavar="TEST",
                                help="Friedman post-hoc test: nemenyi or holm (Siegel-Castellan, Holm-adjusted)."),
    test: str = typer.Option("auto", "--test", metavar="KIND", autocompletion=complete.tests,
                             help="auto (from normality and equal variances, as autorank), nonparametric or "
                                  "parametric."),
    reference: Optional[str] = typer.Option(None, "--reference", metavar="GROUP",
                                            help="The group the LaTeX table marks +/-/= against (default: the first)."),
    alpha: float = typer.Option(0.05, "--alpha", metavar="LEVEL", help="Significance level of the tests, in (0, 1)."),
    n_boot: int = typer.Option(2000, "--n-boot", metavar="N", help="Bootstrap resamples for the A12 CIs, in "
                               f"[{MIN_BOOT}, {MAX_BOOT}]."),
    out: Optional[Path] = typer.Option(None, "--out", metavar="PATH",
                                       help="Write tables (csv, md, tex), figures and COMPARE.md here."),
    no_figures: bool = typer.Option(False, "--no-figures", help="Skip the critical-difference diagrams."),
) -> None:
    """Compare groups of runs on one metric: summary, paired tests (Holm, A12, Cliff's delta), Friedman.

    Groups are compared inside each stratum (the other identity columns), paired by seed when both
    groups hold the same seeds; otherwise a rank-sum test is used and the output says so. A group
    with one run (oracle, nominal) is tested by a one-sample test against its value. The test is
    chosen from the data (--test); --out adds a LaTeX table of medians and IQRs.
    """
    from motorde.analysis import compare as cmp
    from motorde.analysis.results import platform_note

    try:
        check_range("--alpha", alpha, 0.0, 1.0, "a level", low_open=True, high_open=True)
        check_range("--n-boot", n_boot, MIN_BOOT, MAX_BOOT)
        frame, warnings = cmp.load_runs(results)
        frame = cmp.select(frame, metric, experiment, algorithm, variant, point)
        mixed = platform_note(frame)
        if mixed:
            warnings.append(mixed)
        res = cmp.compare(frame, metric=metric, by=by, lower_is_better=not higher_is_better, alpha=alpha,
                          posthoc=posthoc, n_boot=n_boot, sources=[str(r) for r in results], test=test)
        if reference is not None:
            cmp.latex_table(res, reference)  # a bad --reference fails before anything is written
        written = cmp.write(res, out, draw=not no_figures, reference=reference) if out is not None else []
    except UserError as exc:
        print_error(err, str(exc))
        raise typer.Exit(2)
    for line in cmp.terminal_lines(res):
        typer.echo(line)
    for w in warnings:
        err.print(f"warning: {w}", highlight=False, markup=False, soft_wrap=True)
    if out is not None:
        err.print(f"compare: {len(written)} file(s) under {out} (COMPARE.md)", highlight=False, markup=False)
