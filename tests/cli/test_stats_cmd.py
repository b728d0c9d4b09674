"""`motorde stats` prints the fidelity score and puts it in REPORT.md; on the committed results
its log-ratio component equals a recomputation straight from the runs.csv files."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from typer.testing import CliRunner

from motorde.analysis import fidelity, published
from motorde_cli.main import app

RESULTS = Path(__file__).resolve().parents[2] / "results"


@pytest.fixture(scope="module")
def stats_run(tmp_path_factory):
    if not (RESULTS / "exp1" / "runs.csv").exists():
        pytest.skip("no committed results")
    out = tmp_path_factory.mktemp("rep")
    # stats wraps its summary to the terminal width: pinned to what a serial pytest run gets
    # (shutil's fallback of 100 columns), since xdist workers export COLUMNS=80
    result = CliRunner().invoke(app, ["stats", str(RESULTS), "--out", str(out), "--no-figures", "--n-boot", "100"],
                                env={"COLUMNS": "100"})
    assert result.exit_code == 0, result.output
    return result.output, out


def _independent_log_ratio() -> float:
    logs = []
    for tname in published.PERFORMANCE_TABLES:
        pub = published.performance_table(tname)
        runs = pd.read_csv(RESULTS / pub["experiment"] / "runs.csv")
        for r in pub["rows"]:
            if set(r.get("flags") or []) & fidelity.GARBLED_FLAGS:
                continue
            e = runs[(runs["algorithm"] == r.get("algorithm", "mde")) & (runs["variant"] == r["variant"])]
            e = e["mean_abs_error"].to_numpy(float)
            e = e[np.isfinite(e)]
            if e.size:
                logs.append(abs(math.log(e.mean() / r["mean"])))
    return float(np.median(logs))


def test_stats_prints_the_score(stats_run):
    output, _ = stats_run
    # the summary's fidelity line (REPORT.md's summary, as stats prints it)
    assert "Fidelity (Tables 2-5, score): median |log(ours/paper)|" in " ".join(output.split())
    assert "claims C1-C6:" in output


def test_report_carries_the_score_and_it_matches_a_recomputation(stats_run):
    _, out = stats_run
    assert "### Fidelity score" in (out / "REPORT.md").read_text()
    table = pd.read_csv(out / "tables" / "fidelity.csv")
    value = table.loc[table["component"].str.startswith("median |log"), "value"].item()
    assert value == pytest.approx(_independent_log_ratio(), rel=1e-12)
