"""`motorde plot RESULTS --run RUN_ID [--t T]` or `--experiment E --variant V --seed S`; `--experiment E`
alone draws the median |e(t)| band of every variant."""
from __future__ import annotations

from pathlib import Path
from typing import List, Optional

import typer
from rich.console import Console

from motorde.core.errors import UserError
from motorde_cli import complete
from motorde_cli.errors import check_range, print_error

err = Console(stderr=True)


def plot(
    results: Path = typer.Argument(Path("results"), metavar="RESULTS", help="Results folder (default results/)."),
    run: Optional[str] = typer.Option(None, "--run", metavar="RUN_ID", help="The run to draw (`motorde list runs`).",
                                      autocompletion=complete.run_ids),
    experiment: Optional[str] = typer.Option(None, "--experiment", metavar="NAME", autocompletion=complete.experiments,
                                             help="With --variant and --seed: that run; alone: e(t) across runs (a sweep's "
                                                  "name: a panel per point)."),
    variant: Optional[List[str]] = typer.Option(None, "--variant", metavar="NAME", autocompletion=complete.variants,
                                                help="The run's variant; across runs, only these (repeatable)."),
    seed: Optional[int] = typer.Option(None, "--seed", metavar="N", help="The run's seed, in [0, 100000]."),
    t: Optional[float] = typer.Option(None, "--t", metavar="SECONDS",
                                      help="Also draw the memory's Pareto front of the window at this time "
                                           "(seconds, finite, >= 0; the run's window times are checked)."),
    out: Optional[Path] = typer.Option(None, "--out", metavar="PATH", help="Figure folder (default RESULTS/plots)."),
) -> None:
    """Per-run figures: x2 and w_r, u and its bounds, |e|, p_bar against p, J1/J2/front size per
    window, and the front at --t; or, for --experiment alone, the median |e(t)| with a 10-90 % band."""
    from motorde.analysis import runplots
    from motorde.analysis.figures import save
    from motorde.analysis.run_lookup import find_run

    folder = out if out is not None else Path(results) / "plots"
    try:
        check_range("--seed", seed, 0, 100_000)
        check_range("--t", t, 0.0, None, "a time in seconds")
        if folder.exists() and not folder.is_dir():
            raise UserError(f"--out {folder}: exists and is not a directory")
        if run is None and experiment is not None and seed is None:
            from motorde.analysis.results import load_results
            from motorde.analysis.run_lookup import did_you_mean, resolve_experiments

            exps = load_results(Path(results), [])
            names = resolve_experiments(exps, experiment, where=str(results))
            members = [exps[n] for n in names]
            for e in members:
                if not runplots.has_error_signal(e):
                    raise UserError(f"--experiment {experiment}: family {e.family} stores no tracking error e(t) to "
                                    "draw across runs; allowed: one run's arrays (--variant V --seed S, or --run RUN_ID)")
            present = sorted({v for e in members for a, v in e.configured()} | {a for e in members for a, _ in e.configured()})
            for v in variant or []:
                if v not in present:
                    raise UserError(f"--variant: {v!r} is not in {experiment}{did_you_mean(v, present)}; "
                                    f"allowed: {', '.join(present)}")
            if len(members) == 1 and not members[0].config.get("sweep_point"):
                exp = members[0]
                pairs = [(a, v) for a, v in exp.configured() if not variant or v in variant or a in variant]
                fig, skipped = runplots.make_error_band(exp, pairs)
                stem = f"{exp.name}_error_band"
            else:
                fig, skipped = runplots.make_sweep_error_band(experiment, members, variant or None)
                stem = f"{experiment}_error_band"
            if fig is None:
                raise UserError(f"--experiment {experiment}: no per-run arrays (runs/*.npz) found; only runs.csv "
                                "is kept in git, re-run the config to recreate them")
            paths = save(fig, folder, stem)
            if skipped:
                err.print(f"warning: no per-run arrays for {', '.join(skipped)}", highlight=False, markup=False)
        else:
            if run is None and (variant is None or len(variant) != 1 or seed is None):
                raise UserError("--run: missing; give --run RUN_ID, or --experiment, one --variant and --seed")
            found = find_run(results, run_id=run, experiment=experiment, variant=variant[0] if variant else None,
                             seed=seed)
            paths = runplots.plot_run(found, folder, t=t)
    except UserError as exc:
        print_error(err, str(exc))
        raise typer.Exit(2)
    except OSError as exc:  # a read-only results folder, a full disk
        print_error(err, f"--out {folder}: cannot write the figures ({exc.strerror or type(exc).__name__}"
                    f"{f': {exc.filename}' if exc.filename else ''}); allowed: a folder this user can write (--out DIR)")
        raise typer.Exit(2)
    for p in paths:
        if p.suffix == ".png":
            typer.echo(f"{p} (also .pdf)")
