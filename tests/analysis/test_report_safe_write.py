"""`motorde stats RESULTS` without --out never replaces RESULTS/report with a report that lacks
some of its files (exit 2, nothing changed); --force or an explicit --out replaces it."""
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd

from motorde.analysis.report import build_report

ROOT = Path(__file__).resolve().parents[2]


def _runs(results: Path, name: str) -> None:
    d = results / name
    d.mkdir(parents=True)
    e = np.linspace(0.1, 0.2, 4)
    pd.DataFrame({"experiment": name, "algorithm": "mde", "variant": "rand/1/bin", "seed": range(4),
                  "mean_abs_error": e, "std_abs_error": e / 2, "n_error_samples": 581, "mean_nds": 3.0,
                  "diverged": False}).to_csv(d / "runs.csv", index=False)


def _stats(results: Path, *args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "motorde_cli.main", "stats", str(results), "--quiet",
                           "--n-boot", "100", *args], capture_output=True, text=True, cwd=ROOT, timeout=300)


def _files(d: Path) -> dict[str, bytes]:
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def test_a_smaller_report_is_refused_unless_forced(tmp_path):
    results = tmp_path / "results"
    _runs(results, "mine")
    _runs(results, "yours")
    build_report(results, n_boot=100)
    before = _files(results / "report")
    assert "tables/user_yours.csv" in before
    shutil.rmtree(results / "yours")                       # the new report would lose user_yours.*
    p = _stats(results)
    assert p.returncode == 2 and "--out" in p.stderr and "--force" in p.stderr
    assert len(p.stderr.strip().splitlines()) == 1 and _files(results / "report") == before
    assert not list(results.glob(".report.building-*"))   # no scratch folder left behind
    build_report(results, results / "report", n_boot=100)  # asked for by name
    assert "tables/user_yours.csv" not in _files(results / "report")


def test_force_replaces(tmp_path):
    results = tmp_path / "results"
    _runs(results, "mine")
    _runs(results, "yours")
    build_report(results, n_boot=100)
    shutil.rmtree(results / "yours")
    build_report(results, n_boot=100, force=True)
    assert "tables/user_yours.csv" not in _files(results / "report")
