"""`motorde stats` on real (small) CVT runs: Tables I-IV in all three formats, both CVT figures,
the CVT claims, and a REPORT.md that shows them; no DC-motor warnings when there are no DC-motor
results."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import yaml

from motorde.analysis import report
from tests.helpers import run_cli, with_sections

ROOT = Path(__file__).resolve().parents[3]
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


def _small(name: str, **changes) -> dict:
    return with_sections(yaml.safe_load((ROOT / "configs" / f"{name}.yaml").read_text()), **changes)


@pytest.fixture(scope="module")
def cvt_results(tmp_path_factory) -> Path:
    tmp = tmp_path_factory.mktemp("cvt_report")
    configs = {
        "cvt_mde": _small("cvt_mde", seeds=2, jobs=1, optimiser={"NP": 20, "G_max": 5}),
        "cvt_goal_attainment": _small("cvt_goal_attainment", goal_attainment={"maxiter": 15},
                                      algorithms=[{"name": "goal_attainment",
                                                   "protocols": ["table_II", "single_objective"]}]),
    }
    out = tmp / "results"
    for name, raw in configs.items():
        path = tmp / f"{name}.yaml"
        path.write_text(yaml.safe_dump(raw, sort_keys=False))
        p = run_cli("run", path, "--out", out, "--quiet", timeout=600)
        assert p.returncode == 0, p.stderr
    return out


@pytest.fixture(scope="module")
def res(cvt_results):
    """The report of those runs, built once for the tests that only read it."""
    return report.build_report(cvt_results, n_boot=50)


def test_stats_writes_every_cvt_table_in_three_formats(res):
    tables = {p.name for p in res.cvt_tables}
    assert {"cvt_table_I", "cvt_table_II", "cvt_table_III", "cvt_table_IV", "cvt_published_designs",
            "cvt_hypervolume"} <= tables
    for stem in res.cvt_tables:
        for ext in (".csv", ".md", ".tex"):
            assert stem.with_suffix(ext).stat().st_size > 0, stem.with_suffix(ext)
    # Table III has one row per MDE run
    assert len(pd.read_csv(res.out_dir / "tables" / "cvt_table_III.csv")) == 2


def test_stats_draws_both_cvt_figures_and_counts_them(res):
    pngs = {p.name for p in res.figures if p.suffix == ".png"}
    assert {"cvt_fronts.png", "cvt_merged_front.png"} <= pngs
    for p in res.figures:
        assert p.exists() and p.stat().st_size > 1000, p
        if p.suffix == ".png":
            assert p.read_bytes()[:8] == PNG_MAGIC


def test_report_md_has_the_cvt_section_and_no_dc_motor_sections(res):
    md = (res.out_dir / "REPORT.md").read_text()
    assert md.startswith("# Reproduction report: CVT concurrent design (IJNME 2007)")
    assert "## CVT concurrent design (IJNME 2007): Tables I-IV" in md
    assert md.index("**Table I:") < md.index("**Table II:") < md.index("**Table IV")
    assert "![cvt_merged_front](figures/cvt_merged_front.png)" in md
    assert "## Tables 2-5" not in md and "No figures were produced." not in md
    # nothing of the DC-motor paper is missing: there is none of it
    assert not any("fig3_velocity" in w or ".npz" in w for w in res.warnings), res.warnings


def test_cvt_claims_reach_claims_csv(res):
    claims = pd.read_csv(res.out_dir / "claims.csv").set_index("claim")
    for claim in ("cvt_model_calibration", "cvt_W", "cvt_mde_feasible_front", "cvt_ga_start_sensitivity"):
        assert claim in claims.index, claims.index.tolist()
    assert claims.loc["cvt_mde_feasible_front", "verdict"] in ("reproduced", "not reproduced")


def test_cli_stats_counts_the_cvt_tables(cvt_results, tmp_path):
    p = run_cli("stats", cvt_results, "--out", tmp_path / "rep", "--quiet", "--no-figures")
    assert p.returncode == 0, p.stderr
    n_tables = len(list((tmp_path / "rep" / "tables").glob("*.csv")))  # every table, claims included
    assert f"({n_tables} tables," in p.stderr, (n_tables, p.stderr)
