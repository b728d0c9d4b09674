"""`motorde doctor RESULTS [--fix]`: check a results folder (see motorde.runner.doctor)."""
from __future__ import annotations

from pathlib import Path

import typer
from rich.console import Console

from motorde.core.errors import UserError
from motorde_cli.errors import one_line, print_error

err = Console(stderr=True)


def doctor(
    results_dir: Path = typer.Argument(..., help="Results folder (holding <experiment>/ folders) or one experiment folder."),
    fix: bool = typer.Option(False, "--fix", help="Repair what is safe: move damaged runs to damaged/, remove "
                             "orphan npz, stale locks and temp files, rebuild runs.csv."),
) -> None:
    """Check stored runs: damaged or foreign run files, leftover .tmp/.lock files, runs.csv against the
    json files. Exit 0 when nothing is left to fix, 1 when something is."""
    from motorde.runner.doctor import FIXABLE, doctor as check

    try:
        findings = check(results_dir, fix=fix)
    except UserError as exc:
        print_error(err, str(exc))
        raise typer.Exit(2)
    from motorde.core.machine import describe, fingerprint

    out = Console(soft_wrap=True, highlight=False, markup=False)
    out.print(one_line(f"this machine: {describe(fingerprint())}"))
    for f in findings:
        out.print(one_line(f.line()))
    open_ = [f for f in findings if f.kind in FIXABLE and not f.fixed]
    fixed = sum(f.fixed for f in findings)
    notes = len(findings) - len(open_) - fixed
    hint = " (run with --fix)" if open_ and not fix else ""
    err.print(f"doctor: {len(open_)} problem(s) to fix{hint}, {fixed} fixed, {notes} note(s)",
              highlight=False, markup=False, soft_wrap=True)
    if open_:
        raise typer.Exit(1)
