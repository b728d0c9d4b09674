"""`motorde`: run the papers' experiments and analyse their results.

User errors (bad configs, missing files) print one line naming the field, the value and
what is allowed, and exit with status 2; nothing in the results folder is touched.
"""
from __future__ import annotations

import sys
from pathlib import Path
from typing import List, Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from motorde.core.errors import UserError

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Reproduce the DC-motor on-line tuning and CVT concurrent design papers.")
console = Console(stderr=True)


def fail(message: str, code: int = 2) -> None:
    console.print(f"[bold red]error:[/] {message}", highlight=False, soft_wrap=True)
    raise typer.Exit(code)


@app.command()
def run(
    config: Path = typer.Argument(..., help="Experiment config (YAML)."),
    out: Optional[str] = typer.Option(None, "--out", help="Results directory (default: the config's out, results/)."),
    seeds: Optional[int] = typer.Option(None, "--seeds", help="Number of seeds (runs 0..N-1)."),
    variant: Optional[List[str]] = typer.Option(None, "--variant", help="Only this variant (repeatable)."),
    jobs: Optional[int] = typer.Option(None, "--jobs", help="Parallel workers (-1: all cores)."),
    force: bool = typer.Option(False, "--force", help="Recompute runs that are already finished."),
    backend: Optional[str] = typer.Option(None, "--backend", help="joblib backend: loky, threading, sequential, dask."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", help="Dask scheduler address (backend dask)."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress bar."),
) -> None:
    """Run every (algorithm, variant, seed) of CONFIG, skipping finished runs."""
    from motorde.experiments.runner import prepare, run_experiment

    try:
        cfg = prepare(config, out=out, seeds=seeds, jobs=jobs, backend=backend, scheduler=scheduler)
    except UserError as exc:
        fail(str(exc))
    columns = [TextColumn("[bold]{task.fields[exp]}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
               TextColumn("eta"), TimeRemainingColumn(), TextColumn("{task.description}")]
    with Progress(*columns, console=console, disable=quiet, transient=False) as bar:
        task = bar.add_task("", total=None, exp=cfg["experiment"])

        def progress(done: int, total: int, label: str) -> None:
            bar.update(task, completed=done, total=total, description=label)

        try:
            report = run_experiment(config, out=out, seeds=seeds, variants=variant or None, jobs=jobs, force=force,
                                    backend=backend, scheduler=scheduler, progress=progress)
        except UserError as exc:
            fail(str(exc))
    console.print(f"{report.experiment}: {report.executed} run(s) executed, {report.skipped} finished run(s) "
                  f"skipped, {len(report.frame)} row(s) in {report.out_dir / 'runs.csv'} "
                  f"({report.wall_seconds:.1f} s)", highlight=False)
    if "diverged" in report.frame and report.frame["diverged"].astype(bool).any():
        n = int(report.frame["diverged"].astype(bool).sum())
        console.print(f"[yellow]warning:[/] {n} run(s) diverged (see the diverged column)")


@app.command()
def validate(configs: List[Path] = typer.Argument(..., help="Config files to check.")) -> None:
    """Check configs without running anything; exit 2 on the first error."""
    from motorde.experiments.runner import expand, prepare

    for path in configs:
        try:
            cfg = prepare(path)
            n = len(expand(cfg))
        except UserError as exc:
            fail(f"{path}: {exc}")
        console.print(f"{path}: ok ({cfg['family']}, {n} runs)", highlight=False)


@app.command()
def options(family: str = typer.Argument("dc_motor", help="Family whose keys to list.")) -> None:
    """List every config key of a family with its default and meaning."""
    from rich.table import Table

    from motorde.experiments.config import common_schema
    from motorde.experiments.families import FAMILY_MODULES, get_family
    from motorde.experiments.schema import describe

    if family not in FAMILY_MODULES:
        fail(f"family: {family!r} is not valid; allowed: {', '.join(FAMILY_MODULES)}")
    table = Table("key", "default", "meaning", show_lines=False)
    for key, default, doc in describe({**common_schema(tuple(FAMILY_MODULES)), **get_family(family).SCHEMA}):
        table.add_row(key, default, doc)
    Console().print(table)


def main() -> None:  # pragma: no cover - console entry
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
