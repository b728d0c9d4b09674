"""`motorde`: run the papers' experiments and analyse their results.

User errors (bad configs, missing files) print one line naming the field, the value and
what is allowed, and exit with status 2; nothing in the results folder is touched.
"""
from __future__ import annotations

import signal
from pathlib import Path
from typing import List, Optional

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

from motorde.core.errors import UserError
from motorde_cli.errors import print_error

app = typer.Typer(add_completion=False, no_args_is_help=True, pretty_exceptions_enable=False,
                  help="Reproduce the DC-motor on-line tuning and CVT concurrent design papers.")
console = Console(stderr=True)


def fail(message: str, code: int = 2) -> None:
    print_error(console, message)
    raise typer.Exit(code)


def _terminate(signum, frame) -> None:
    raise KeyboardInterrupt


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
    reading: Optional[List[str]] = typer.Option(None, "--reading", help="Reading overlay: a name under "
                                                "configs/readings/ or a path (repeatable, applied in order)."),
    set_: Optional[List[str]] = typer.Option(None, "--set", help="Override a key: dotted.key=value, value "
                                             "parsed as YAML (repeatable; applied after --reading)."),
) -> None:
    """Run every (sweep point, algorithm, variant, seed) of CONFIG, skipping finished runs.

    The config is validated first (same check as `motorde validate`); nothing is written
    unless it passes. Ctrl-C keeps every finished run; re-running the command resumes.
    """
    from motorde.experiments.runner import BatchInterrupted, plan, run_experiment

    try:
        points = plan(config, variants=variant or None, out=out, seeds=seeds, jobs=jobs, backend=backend,
                      scheduler=scheduler, readings=reading or None, sets=set_ or None)
    except UserError as exc:
        fail(str(exc))
    label = points[0][0].name if len(points) == 1 else f"{points[0][0].name.split('__')[0]} ({len(points)} points)"
    columns = [TextColumn("[bold]{task.fields[exp]}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
               TextColumn("eta"), TimeRemainingColumn(), TextColumn("{task.description}")]
    with Progress(*columns, console=console, disable=quiet, transient=False) as bar:
        task = bar.add_task("", total=None, exp=label)

        def progress(done: int, total: int, text: str) -> None:
            bar.update(task, completed=done, total=total, description=text)

        previous = signal.signal(signal.SIGTERM, _terminate)  # SIGTERM (e.g. a cluster's scheduler) ends like Ctrl-C
        try:
            report = run_experiment(config, out=out, seeds=seeds, variants=variant or None, jobs=jobs, force=force,
                                    backend=backend, scheduler=scheduler, progress=progress,
                                    readings=reading or None, sets=set_ or None)
        except UserError as exc:
            fail(str(exc))
        except BatchInterrupted as exc:
            r = exc.report
            bar.stop()
            console.print(f"interrupted: {r.executed} run(s) finished in this batch and kept; "
                          f"{r.skipped} were already finished; {len(r.frame)} row(s) in runs.csv. "
                          "Run the same command again to resume.", highlight=False, markup=False, soft_wrap=True)
            raise typer.Exit(130)
        finally:
            signal.signal(signal.SIGTERM, previous)
    where = report.out_dir / "runs.csv" if not report.points or len(report.points) == 1 else \
        f"{len(report.points)} sweep folders under {report.out_dir}"
    elsewhere = f" ({report.finished_elsewhere} by another process)" if report.finished_elsewhere else ""
    console.print(f"{report.experiment}: {report.executed} run(s) executed, {report.skipped} finished run(s) "
                  f"skipped{elsewhere}, {len(report.frame)} row(s) in {where} "
                  f"({report.wall_seconds:.1f} s)", highlight=False, markup=False, soft_wrap=True)
    if "diverged" in report.frame and report.frame["diverged"].astype(bool).any():
        n = int(report.frame["diverged"].astype(bool).sum())
        console.print(f"[yellow]warning:[/] {n} run(s) diverged (see the diverged column)", soft_wrap=True)


@app.command()
def validate(
    configs: List[Path] = typer.Argument(..., help="Config files to check."),
    reading: Optional[List[str]] = typer.Option(None, "--reading", help="Reading overlay applied to each config."),
    set_: Optional[List[str]] = typer.Option(None, "--set", help="dotted.key=value applied to each config."),
) -> None:
    """Check configs without running or writing anything; one line per error, exit 2 if any fails."""
    from motorde.experiments.runner import plan

    from motorde.experiments.cvt_calibration import is_calibration_config, resolve_calibration_config
    from motorde.experiments.overrides import load_with_base

    failed = False
    for path in configs:
        try:
            raw = load_with_base(path)
            if is_calibration_config(raw):  # input of `motorde calibrate`, not of `motorde run`
                resolve_calibration_config(raw)
                console.print(f"{path}: ok (cvt calibration)", highlight=False, markup=False, soft_wrap=True)
                continue
            points = plan(path, readings=reading or None, sets=set_ or None)
        except UserError as exc:
            print_error(console, f"{path}: {exc}")
            failed = True
            continue
        n = sum(len(specs) for _, specs in points)
        family = points[0][0].cfg["family"]
        grid = f", {len(points)} sweep points" if len(points) > 1 or points[0][0].labels else ""
        console.print(f"{path}: ok ({family}, {n} runs{grid})", highlight=False, markup=False, soft_wrap=True)
    if failed:
        raise typer.Exit(2)


@app.command()
def options(family: str = typer.Argument("dc_motor", help="Family whose keys to list.")) -> None:
    """List every config key of a family with its default and meaning."""
    from rich.table import Table

    from motorde.core.schema import describe
    from motorde.experiments.config import common_schema
    from motorde.experiments.families import FAMILY_MODULES, get_family

    if family not in FAMILY_MODULES:
        fail(f"family: {family!r} is not valid; allowed: {', '.join(FAMILY_MODULES)}")
    table = Table("key", "default", "meaning", show_lines=False)
    for key, default, doc in describe({**common_schema(tuple(FAMILY_MODULES)), **get_family(family).SCHEMA}):
        table.add_row(key, default, doc)
    Console().print(table)


from motorde_cli.stats_cmd import stats  # noqa: E402
app.command()(stats)


from motorde_cli.calibrate_cmd import calibrate  # noqa: E402
app.command()(calibrate)


from motorde_cli.readings_cmd import readings  # noqa: E402
app.command()(readings)


def main() -> None:  # pragma: no cover - console entry
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
