"""`motorde stats RESULTS` without --out never replaces RESULTS/report with a report that lacks
some of its files (exit 2, nothing changed); --force or an explicit --out replaces it."""
import json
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


def _paper_folder(tmp_path: Path) -> tuple[Path, dict[str, bytes]]:
    """A folder of someone's own: figures/, tables/, notes (a paper being written)."""
    paper = tmp_path / "paper"
    for name, data in (("figures/fig1.png", b"my figure"), ("tables/mine.csv", b"a,b\n1,2\n"), ("notes.txt", b"x")):
        (paper / name).parent.mkdir(parents=True, exist_ok=True)
        (paper / name).write_bytes(data)
    return paper, _files(paper)


def test_out_keeps_every_file_it_did_not_write(tmp_path, monkeypatch):
    """`stats --out DIR` used to remove DIR/figures and DIR/tables whole and unlink REPORT.md;
    `--out .` in a paper's folder deleted its figures. It now writes and removes only the files
    of its manifest."""
    from motorde.analysis.report import MANIFEST

    results = tmp_path / "results"
    _runs(results, "mine")
    _runs(results, "yours")
    paper, own = _paper_folder(tmp_path)
    monkeypatch.chdir(paper)
    build_report(results, Path("."), n_boot=100)
    after = _files(paper)
    assert {k: after[k] for k in own} == own and "REPORT.md" in after and "tables/user_yours.csv" in after
    listed = json.loads((paper / MANIFEST).read_text())["files"]
    assert set(listed) == set(after) - set(own) - {MANIFEST}
    shutil.rmtree(results / "yours")  # the next report has fewer files: only the report's own go
    build_report(results, Path("."), n_boot=100)
    again = _files(paper)
    assert {k: again[k] for k in own} == own and "tables/user_yours.csv" not in again and "REPORT.md" in again


def test_out_never_overwrites_a_file_it_did_not_write_unless_forced(tmp_path):
    results = tmp_path / "results"
    _runs(results, "mine")
    paper, own = _paper_folder(tmp_path)
    (paper / "REPORT.md").write_text("my own report")
    from typer.testing import CliRunner

    from motorde_cli.main import app

    p = CliRunner().invoke(app, ["stats", str(results), "--out", str(paper), "--quiet", "--n-boot", "100"])
    assert p.exit_code == 2 and "REPORT.md" in p.stderr and "--force" in p.stderr, p.output
    assert len(p.stderr.strip().splitlines()) == 1 and _files(paper) == {**own, "REPORT.md": b"my own report"}
    build_report(results, paper, n_boot=100, force=True)
    assert (paper / "REPORT.md").read_text() != "my own report"
    assert {k: _files(paper)[k] for k in own} == own
