"""`motorde show RUN_ID [RESULTS]`: one run's settings and summary."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import typer
from rich.console import Console

from motorde.core.errors import UserError
from motorde.core.machine import FINGERPRINT_COLUMNS
from motorde_cli import complete
from motorde_cli.errors import print_error

err = Console(stderr=True)
IDENTITY = ("experiment", "algorithm", "variant", "seed")
PROVENANCE = ("run_key", "config_hash", "git_commit", "motorde_version", "plugins", *FINGERPRINT_COLUMNS, "wall_seconds")


def _plain(v):
    if isinstance(v, (np.integer,)):
        return int(v)
    if isinstance(v, (np.floating, float)):
        return None if np.isnan(v) else float(v)
    if isinstance(v, np.bool_):
        return bool(v)
    return v


def show(
    run_id: str = typer.Argument(..., metavar="RUN_ID", help="A run id (see `motorde list runs`), or a unique prefix.",
                                 autocompletion=complete.run_ids),
    results: Path = typer.Argument(Path("results"), metavar="RESULTS", help="Results folder (default results/)."),
    format: str = typer.Option("text", "--format", metavar="FORMAT", help="text or json."),
) -> None:
    """Print one run's settings (variant, algorithm parameters, provenance) and summary metrics."""
    from motorde.analysis.run_lookup import find_run

    try:
        if format not in ("text", "json"):
            raise UserError(f"--format: {format!r} is not valid; allowed: text, json")
        run = find_run(results, run_id=run_id)
    except UserError as exc:
        print_error(err, str(exc))
        raise typer.Exit(2)
    row = {k: _plain(v) for k, v in run.row.items()}
    summary = {k: v for k, v in row.items() if k not in IDENTITY + PROVENANCE}
    rec = {"run_id": run.run_id, "folder": str(run.experiment.dir), **{k: row.get(k) for k in IDENTITY},
           "settings": run.variant_settings() or None, "summary": summary,
           "provenance": {k: row.get(k) for k in PROVENANCE if k in row},
           "arrays": str(run.experiment.npz_path(run.row) or "") or None}
    if format == "json":
        typer.echo(json.dumps(rec, indent=2, default=str))
        return
    typer.echo(f"{rec['run_id']}  ({rec['folder']})")
    typer.echo("  " + ", ".join(f"{k} {rec[k]}" for k in IDENTITY))
    if rec["settings"]:
        typer.echo("settings:")
        v = rec["settings"]["variant"]
        typer.echo("  variant " + ", ".join(f"{k} {x}" for k, x in v.items()))
        if rec["settings"]["params"]:
            typer.echo("  params " + ", ".join(f"{k} {x}" for k, x in rec["settings"]["params"].items()))
    else:
        typer.echo("settings: (no resolved_config.yaml beside runs.csv; `motorde run` writes it)")
    typer.echo("summary:")
    for k, v in summary.items():
        typer.echo(f"  {k:<20} {v}")
    typer.echo("provenance:")
    for k, v in rec["provenance"].items():
        typer.echo(f"  {k:<20} {v}")
    typer.echo(f"arrays: {rec['arrays'] or '(per-run npz not kept)'}")
