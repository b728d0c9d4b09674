"""`motorde stats RESULTS [--out DIR]`: the report (REPORT.md, index.html, tables, figures, claims)."""
from __future__ import annotations

import re
import shutil
import textwrap
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console

from motorde.core.errors import UserError
from motorde_cli.errors import check_range, print_error

err = Console(stderr=True)
# bootstrap resamples of the A12 intervals: fewer make the 95 % interval's ends noise, more cost
# memory in proportion (a resample is a vector per comparison) for no visible change
MIN_BOOT, MAX_BOOT = 100, 100_000


def _plain(text: str) -> str:
    """Report Markdown as terminal text: links keep their label, emphasis marks go."""
    text = re.sub(r"\[([^\]]+)\]\([^)]+\)", r"\1", text)
    return text.replace("**", "").replace("`", "")


def stats(
    results_dir: Path = typer.Argument(..., metavar="RESULTS", help="Results directory holding <experiment>/runs.csv."),
    out: Optional[Path] = typer.Option(None, "--out", metavar="PATH",
                                       help="Report directory (default: RESULTS/report, replaced only when the new "
                                            "report loses none of its files; see --force)."),
    n_boot: int = typer.Option(2000, "--n-boot", metavar="N", help="Bootstrap resamples for the A12 CIs, in "
                               f"[{MIN_BOOT}, {MAX_BOOT}]."),
    no_figures: bool = typer.Option(False, "--no-figures", help="Skip the figures."),
    force: bool = typer.Option(False, "--force", help="Replace RESULTS/report even if the new report has fewer files."),
    quiet: bool = typer.Option(False, "--quiet", help="Do not print the summary."),
) -> None:
    """Tables 2-8 and CVT Tables I-IV beside the papers, tests, figures, claims: REPORT.md and index.html.

    Prints the report's summary (one line per claim, the fidelity and data-quality headlines).
    """
    from motorde.analysis.report import build_report

    try:
        check_range("--n-boot", n_boot, MIN_BOOT, MAX_BOOT)
        res = build_report(results_dir, out, n_boot=n_boot, figures=not no_figures, force=force)
    except UserError as exc:
        print_error(err, str(exc))
        raise typer.Exit(2)
    if not quiet and res.document is not None:
        width = max(60, min(shutil.get_terminal_size((100, 24)).columns, 120))
        for para in res.document.sections[0].text:
            lead = "  " if para.startswith("- ") else ""
            typer.echo(textwrap.fill(_plain(para), width=width, subsequent_indent=lead + "  "))
    for w in res.warnings:
        err.print(f"warning: {w}", highlight=False, markup=False, soft_wrap=True)
    err.print(f"report: {res.out_dir / 'REPORT.md'} and index.html ({len(res.tables) + len(res.cvt_tables)} tables, "
              f"{len(res.figures)} figure files, {len(res.claims)} claims)", highlight=False, markup=False)
