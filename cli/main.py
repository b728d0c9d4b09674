"""`motorde`: run the papers' experiments and analyse their results.

User errors (bad configs, missing files) print one line naming the field, the value and
what is allowed, and exit with status 2; nothing in the results folder is touched.
"""
from __future__ import annotations

import signal
from pathlib import Path
from typing import List, Optional

import typer
import typer.core
from rich.console import Console

from motorde.core.errors import UserError
from rich.markup import escape

from motorde_cli import complete
from motorde_cli.progress import BatchProgress
from motorde_cli.errors import one_line, print_error

# Typer prints an argument's Python type after its name ("CONFIG <list[Path]>"); the metavar
# already says what to give, so arguments show only that, as click and argparse do.
if hasattr(typer.core.TyperArgument, "display_type_rich"):
    typer.core.TyperArgument.display_type_rich = lambda self, ctx: None

class FullHelpGroup(typer.core.TyperGroup):
    """The command list of `motorde --help` with each command's whole summary (the first paragraph
    of its docstring), wrapped to the terminal, instead of click's cut at ~45 characters with "...".

    It also takes ``--plugin MODULE`` anywhere on the line (before ``--``), for every command:
    the plugins are imported before the command parses its own arguments, so a plugin's family
    or optimiser is known to each of them (docs/plugins.md)."""

    def parse_args(self, ctx, args):
        from motorde_cli.plugin_args import load_cli_plugins

        args = load_cli_plugins(list(args), resilient=ctx.resilient_parsing,
                                fail=lambda message: (print_error(console, message), ctx.exit(2)))
        return super().parse_args(ctx, args)

    def format_commands(self, ctx, formatter) -> None:
        import inspect

        rows = []
        for name in self.list_commands(ctx):
            cmd = self.get_command(ctx, name)
            if cmd is None or cmd.hidden:
                continue
            text = inspect.cleandoc(cmd.short_help or cmd.help or "")
            rows.append((name, " ".join(text.split("\n\n")[0].split())))
        if rows:
            with formatter.section("Commands"):
                formatter.write_dl(rows)


# Plain (click) help rather than rich panels: option values show their hints (PATH, NAME, N) and
# flags show none, and help text in square brackets is printed as written.
app = typer.Typer(no_args_is_help=True, pretty_exceptions_enable=False, rich_markup_mode=None, cls=FullHelpGroup,
                  context_settings={"help_option_names": ["-h", "--help"], "max_content_width": 120},
                  help="Reproduce the DC-motor on-line tuning and CVT concurrent design papers.")
console = Console(stderr=True)
FORMATS = ("text", "json", "md")


def _version(value: bool) -> None:
    if value:
        from motorde import __version__

        typer.echo(f"motorde {__version__}")
        raise typer.Exit()


@app.callback()
def _main(version: bool = typer.Option(False, "--version", callback=_version, is_eager=True,
                                       help="Print the version and exit."),
          plugin: Optional[List[str]] = typer.Option(None, "--plugin", metavar="MODULE",
                                                     help="Import a plugin module or .py file first (repeatable; "
                                                          "accepted anywhere on the line; docs/plugins.md).")) -> None:
    """Reproduce the DC-motor on-line tuning and CVT concurrent design papers."""


def _format(value: str, allowed: tuple[str, ...] = FORMATS) -> str:
    if value not in allowed:
        from motorde.core.errors import did_you_mean

        fail(f"--format: {value!r} is not valid{did_you_mean(value, allowed)}; allowed: {', '.join(allowed)}")
    return value


def fail(message: str, code: int = 2) -> None:
    print_error(console, message)
    raise typer.Exit(code)


_SIGNALLED: list[int] = []


def _terminate(signum, frame) -> None:
    _SIGNALLED.append(signum)
    raise KeyboardInterrupt


@app.command()
def run(
    # readable=False: the loader reports an unreadable file in one line (typer's check is a usage box)
    config: Path = typer.Argument(..., metavar="CONFIG", help="Experiment config (YAML).", readable=False,
                                  autocompletion=complete.configs),
    out: Optional[Path] = typer.Option(None, "--out", metavar="PATH",
                                       help="Results directory (default: the config's out, results/)."),
    seeds: Optional[int] = typer.Option(None, "--seeds", metavar="N", help="Number of seeds (runs 0..N-1), in "
                                        "[1, 100000]."),
    variant: Optional[List[str]] = typer.Option(None, "--variant", metavar="NAME",
                                                help="Only this variant or algorithm (repeatable); the oracle "
                                                     "runs only when named.", autocompletion=complete.variants),
    jobs: Optional[int] = typer.Option(None, "--jobs", metavar="N", help="Parallel workers, in [1, 4096] (-1: all "
                                       "cores)."),
    force: bool = typer.Option(False, "--force", help="Recompute runs that are already finished."),
    backend: Optional[str] = typer.Option(None, "--backend", metavar="NAME",
                                          help="joblib backend: loky, threading, sequential, dask."),
    scheduler: Optional[str] = typer.Option(None, "--scheduler", metavar="ADDRESS",
                                            help="Dask scheduler address (backend dask)."),
    quiet: bool = typer.Option(False, "--quiet", help="No progress (a bar on a terminal, else a line every 5 s)."),
    reading: Optional[List[str]] = typer.Option(None, "--reading", metavar="NAME", help="Reading overlay: a name under "
                                                "configs/readings/ or a path (repeatable, applied in order).",
                                                autocompletion=complete.readings),
    set_: Optional[List[str]] = typer.Option(None, "--set", metavar="KEY=VALUE", help="Override a key: dotted.key=value, value "
                                             "parsed as YAML (repeatable; applied after --reading)."),
    dry_run: bool = typer.Option(False, "--dry-run", help="Validate and plan; print every run and whether it "
                                 "is finished, to do or damaged; write nothing."),
) -> None:
    """Run every (sweep point, algorithm, variant, seed) of CONFIG, skipping finished runs.

    The config is validated first (same check as `motorde validate`); nothing is written
    unless it passes. Ctrl-C keeps every finished run; re-running the command resumes.
    """
    from motorde.runner.runner import BatchInterrupted, plan, run_experiment

    out = str(out) if out is not None else None
    if dry_run:
        _dry_run(config, out=out, seeds=seeds, variant=variant, jobs=jobs, backend=backend, scheduler=scheduler,
                 force=force, reading=reading, set_=set_)
        return
    try:
        points = plan(config, variants=variant or None, out=out, seeds=seeds, jobs=jobs, backend=backend,
                      scheduler=scheduler, readings=reading or None, sets=set_ or None)
    except UserError as exc:
        fail(str(exc))
    label = points[0][0].name if len(points) == 1 else f"{points[0][0].name.split('__')[0]} ({len(points)} points)"
    bar = BatchProgress(console, label, quiet=quiet)
    with bar as progress:
        previous = signal.signal(signal.SIGTERM, _terminate)  # SIGTERM (e.g. a cluster's scheduler) ends like Ctrl-C
        try:
            report = run_experiment(config, out=out, seeds=seeds, variants=variant or None, jobs=jobs, force=force,
                                    backend=backend, scheduler=scheduler, progress=progress,
                                    readings=reading or None, sets=set_ or None)
        except UserError as exc:
            bar.stop()
            fail(str(exc))
        except OSError as exc:  # the runner turns write failures into UserErrors; this is the last net
            bar.stop()
            fail(f"{exc.filename or 'output'}: {exc.strerror or type(exc).__name__}")
        except BatchInterrupted as exc:
            r = exc.report
            bar.stop()
            console.print(f"interrupted: {r.executed} run(s) finished in this batch and kept; "
                          f"{r.skipped} were already finished; {len(r.frame)} row(s) in runs.csv. "
                          "Run the same command again to resume.", highlight=False, markup=False, soft_wrap=True)
            raise typer.Exit(exc.exit_code)
        except KeyboardInterrupt:  # outside the batch's own handling: before its first run or after its end
            bar.stop()
            console.print("interrupted outside the batch (before its first run or after its end); every "
                          "finished run is stored. Run the same command again.",
                          highlight=False, markup=False, soft_wrap=True)
            raise typer.Exit(128 + (_SIGNALLED[-1] if _SIGNALLED else signal.SIGINT))
        finally:
            signal.signal(signal.SIGTERM, previous)
    for w in report.warnings:
        console.print(f"[yellow]warning:[/] {escape(one_line(w))}", highlight=False, soft_wrap=True)
    where = report.out_dir / "runs.csv" if not report.points or len(report.points) == 1 else \
        f"{len(report.points)} sweep folders under {report.out_dir}"
    elsewhere = f" ({report.finished_elsewhere} by another process)" if report.finished_elsewhere else ""
    others = f" (and {report.other_rows} row(s) of other configs, kept)" if report.other_rows else ""
    console.print(f"{report.experiment}: {report.executed} run(s) executed, {report.skipped} finished run(s) "
                  f"skipped{elsewhere}, {len(report.frame)} row(s) in {where}{others} "
                  f"({report.wall_seconds:.1f} s)", highlight=False, markup=False, soft_wrap=True)
    if "diverged" in report.frame and report.frame["diverged"].astype(bool).any():
        n = int(report.frame["diverged"].astype(bool).sum())
        console.print(f"[yellow]warning:[/] {n} run(s) diverged (see the diverged column)", soft_wrap=True)


def _dry_run(config: Path, *, out, seeds, variant, jobs, backend, scheduler, force, reading, set_) -> None:
    """`motorde run --dry-run`: one line per run on stdout (status, folder/run id), a summary on stderr."""
    from collections import Counter

    from motorde.runner.runner import dry_run as plan_dry

    try:
        rows = plan_dry(config, variants=variant or None, force=force, out=out, seeds=seeds, jobs=jobs,
                        backend=backend, scheduler=scheduler, readings=reading or None,
                        sets=set_ or None)
    except UserError as exc:
        fail(str(exc))
    stdout = Console(soft_wrap=True, highlight=False, markup=False)
    for exp_dir, spec, status in rows:
        stdout.print(one_line(f"{status.split(':')[0]:8} {exp_dir / 'runs' / spec.run_id}"
                              + (f"  ({status.split(': ', 1)[1]})" if status.startswith("damaged") else "")))
    counts = Counter(status.split(":")[0] for _, _, status in rows)
    summary = ", ".join(f"{n} {k}" for k, n in sorted(counts.items())) or "no runs"
    console.print(f"dry run: {len(rows)} run(s): {summary}; nothing written", highlight=False, markup=False,
                  soft_wrap=True)


def _family_of(config: Path) -> str | None:
    """The family a config file names, None when it names none or cannot be read (an overlay is
    checked against the configs beside its folder; a broken file there is not the overlay's fault)."""
    from motorde.runner.overrides import load_with_base

    try:
        raw = load_with_base(config)
    except UserError:
        return None
    return raw.get("family") if isinstance(raw, dict) else None


def _validate_one(path: Path, reading: list[str] | None, set_: list[str] | None) -> tuple[str, dict]:
    """(the ok line, the json record's fields) for one config; UserError when it is invalid."""
    from motorde.families.cvt.calibration import resolve_calibration_config
    from motorde.runner.kind import config_kind
    from motorde.runner.overrides import load_reading, load_with_base
    from motorde.runner.runner import plan

    raw = load_with_base(path)
    kind = config_kind(raw)
    if kind == "study":  # input of `motorde readings`
        from motorde.study import design as exr
        from motorde.study.study_file import load_study

        counts = exr.plan_counts(load_study(path))  # resolves every screening point's configs
        n = {phase: sum(c.values()) for phase, c in counts.items()}
        return (f"{path}: ok (reading study, {n['screening']} screening runs, at most "
                f"{n['followup (at most)']} follow-up and {n['fit']} fit runs)", {"family": "reading study", "runs": n})
    if kind == "calibration":  # input of `motorde calibrate`, not of `motorde run`
        resolve_calibration_config(raw)
        return f"{path}: ok (cvt calibration)", {"family": "cvt calibration"}
    if kind == "overlay":
        # an overlay is not a config: it must compose with every shipped config of its family
        name, _ = load_reading(str(path))  # checks the reading block, family included
        family = raw["reading"]["family"]
        targets = [c for c in sorted(path.resolve().parent.parent.glob("*.yaml")) if _family_of(c) == family]
        for target in targets:
            plan(target, readings=[str(path)])
        return (f"{path}: ok (reading overlay '{name}', composes with {len(targets)} {family} config(s))",
                {"family": family, "reading": name, "composes_with": [str(t) for t in targets]})
    points = plan(raw, readings=reading, sets=set_)  # the mapping already read: the file is parsed once
    n = sum(len(specs) for _, specs in points)
    family = points[0][0].cfg["family"]
    sweep = len(points) > 1 or bool(points[0][0].labels)
    grid = f", {len(points)} sweep points" if sweep else ""
    return f"{path}: ok ({family}, {n} runs{grid})", {"family": family, "runs": n,
                                                      "sweep_points": len(points) if sweep else 0}


@app.command()
def validate(configs: List[Path] = typer.Argument(..., metavar="CONFIG", help="Config files to check.",
                                           readable=False, autocompletion=complete.configs),
             reading: Optional[List[str]] = typer.Option(None, "--reading", metavar="NAME",
                                                         help="Reading overlay applied to each config."),
             set_: Optional[List[str]] = typer.Option(None, "--set", metavar="KEY=VALUE",
                                                      help="dotted.key=value applied to each config."),
             format: str = typer.Option("text", "--format", metavar="FORMAT",
                                        help="text (ok lines on stdout, errors on stderr) or json (one "
                                             "record per config on stdout).")) -> None:
    """Check configs without running or writing anything; one line per config, exit 2 if any fails."""
    import json

    _format(format, ("text", "json"))
    out = Console(soft_wrap=True)  # ok lines are the command's output: stdout, so scripts can read them
    failed, records = False, []
    for path in configs:
        try:
            line, record = _validate_one(path, reading or None, set_ or None)
        except UserError as exc:
            records.append({"config": str(path), "ok": False, "error": str(exc)})
            if format == "text":
                print_error(console, f"{path}: {exc}")
            failed = True
            continue
        except (RecursionError, MemoryError, OverflowError) as exc:  # a limit missed: still one line per file
            records.append({"config": str(path), "ok": False, "error": f"internal error ({type(exc).__name__})"})
            if format == "text":
                print_error(console, f"{path}: internal error while checking ({type(exc).__name__}); please report it")
            failed = True
            continue
        records.append({"config": str(path), "ok": True, **record})
        if format == "text":
            out.print(line, highlight=False, markup=False)
    if format == "json":
        typer.echo(json.dumps(records, indent=2))
    if failed:
        raise typer.Exit(2)


@app.command()
def options(family: str = typer.Argument("dc_motor", metavar="FAMILY", help="Family whose keys to list.",
                                         autocompletion=complete.families),
            format: str = typer.Option("text", "--format", metavar="FORMAT",
                                       help="text (for reading), json (for scripts) or md (a table).")) -> None:
    """List every config key of a family with its default and meaning."""
    from motorde_cli.options_cmd import render_options

    from motorde.families import FAMILY_MODULES

    _format(format)
    if family not in FAMILY_MODULES:
        from motorde.core.errors import did_you_mean

        fail(f"family: {family!r} is not valid{did_you_mean(family, FAMILY_MODULES)}; allowed: {', '.join(FAMILY_MODULES)}")
    typer.echo(render_options(family, format))


from motorde_cli.stats_cmd import stats  # noqa: E402
app.command()(stats)


from motorde_cli.calibrate_cmd import calibrate  # noqa: E402
app.command()(calibrate)


from motorde_cli.readings_cmd import readings  # noqa: E402
app.command()(readings)


from motorde_cli.doctor_cmd import doctor  # noqa: E402
app.command()(doctor)


from motorde_cli.compare_cmd import compare  # noqa: E402
app.command()(compare)


from motorde_cli.list_cmd import list_  # noqa: E402
app.command("list")(list_)


from motorde_cli.show_cmd import show  # noqa: E402
app.command()(show)


from motorde_cli.plot_cmd import plot  # noqa: E402
app.command()(plot)


def main() -> None:  # pragma: no cover - console entry
    app()


if __name__ == "__main__":  # pragma: no cover
    main()
