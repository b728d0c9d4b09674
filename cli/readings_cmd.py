"""`motorde readings STUDY`: the reading-robustness study (screening, follow-up, fitted reading).

The phases are :func:`motorde.study.pipeline.run_study`'s; this module parses the flags, shows
the progress and turns an interruption into its exit status.
"""
from __future__ import annotations

import signal
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console

from motorde.core.errors import UserError
from motorde_cli.errors import print_error

err = Console(stderr=True)


def _say(msg: str) -> None:
    err.print(msg, highlight=False, markup=False, soft_wrap=True)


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
    from motorde.study.pipeline import PHASES, plan_lines, run_study

    if until not in PHASES:
        print_error(err, f"--until: {until!r} is not valid; allowed: {', '.join(PHASES)}")
        raise typer.Exit(2)
    if plan:
        try:
            lines = plan_lines(study)
        except UserError as exc:
            print_error(err, str(exc))
            raise typer.Exit(2)
        for line in lines:
            typer.echo(line)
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
