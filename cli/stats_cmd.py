"""`motorde stats RESULTS_DIR [--out DIR]`: the paper's tables, figures and claims from stored runs."""
from __future__ import annotations

from pathlib import Path
from typing import Optional

import typer
from rich.console import Console
from rich.markup import escape
from rich.table import Table as RichTable

from motorde.core.errors import UserError
from motorde_cli.errors import print_error

err = Console(stderr=True)

SHOWN = {  # the columns printed in the terminal (files hold every column)
    "perf": ["variant", "runs", "diverged", "mean", "mean (paper)", "mean ratio", "std", "std (paper)",
             "best", "best (paper)", "worst", "worst (paper)", "mean_nds", "mean_nds (paper)", "paper flags"],
    "wil": ["comparison", "pairs", "R+", "R-", "p", "p Holm", "R+ (paper)", "R- (paper)", "p (paper)",
            "rank-sum p", "A12", "unpaired / missing"],
    "claims": ["claim", "verdict", "evidence", "paper"],
    "fidelity": ["component", "value", "rows", "meaning"],
    "dq": ["experiment", "algorithm", "variant", "runs", "missing seeds", "diverged", "faulty (NaN)"],
}


def _rich(table, columns) -> RichTable:
    from motorde.analysis.tables import fmt

    cols = [c for c in columns if c in table.frame.columns]
    rt = RichTable(*cols, title=table.title, show_lines=False, title_justify="left")
    for rec in table.frame[cols].astype(object).itertuples(index=False, name=None):
        rt.add_row(*[fmt(v) for v in rec])
    return rt


def stats(
    results_dir: Path = typer.Argument(..., help="Results directory holding <experiment>/runs.csv."),
    out: Optional[Path] = typer.Option(None, "--out", help="Report directory (default: RESULTS_DIR/report)."),
    n_boot: int = typer.Option(2000, "--n-boot", min=100, help="Bootstrap resamples for the A12 CIs."),
    no_figures: bool = typer.Option(False, "--no-figures", help="Skip the figures."),
    quiet: bool = typer.Option(False, "--quiet", help="Do not print the tables."),
) -> None:
    """Tables 2-8 beside the paper, Wilcoxon tests, figures and the claims report."""
    from motorde.analysis.report import build_report

    try:
        res = build_report(results_dir, out, n_boot=n_boot, figures=not no_figures)
    except UserError as exc:
        print_error(err, str(exc))
        raise typer.Exit(2)
    con = Console()
    if not con.is_terminal:
        con = Console(width=200)
    if not quiet:
        for t in res.tables:
            if t.name == "data_quality":
                con.print(_rich(t, SHOWN["dq"]))
            elif t.name.startswith(("table2", "table3", "table4", "table5")):
                con.print(_rich(t, SHOWN["perf"]))
            elif t.name.endswith("_wilcoxon"):
                con.print(_rich(t, SHOWN["wil"]))
            elif t.name == "claims":
                con.print(_rich(t, SHOWN["claims"]))
            elif t.name == "fidelity":
                con.print(_rich(t, SHOWN["fidelity"]))
    for w in res.warnings:
        err.print(f"[yellow]warning:[/] {escape(w)}", highlight=False, soft_wrap=True)
    err.print(f"report: {res.out_dir / 'REPORT.md'} ({len(res.tables) + len(res.cvt_tables)} tables, {len(res.figures)} figure files, "
              f"{len(res.claims)} claims)", highlight=False, markup=False)
