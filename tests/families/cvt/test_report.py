"""`motorde stats` on real (small) CVT runs: Tables I-IV in all three formats, both CVT figures,
the CVT claims, and a REPORT.md that shows them; no DC-motor warnings when there are no DC-motor
results."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import yaml

from motorde.analysis import report
from motorde.families.cvt.report import write_cvt_report
from motorde.runner.config import load_yaml, resolve_config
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


# --- regression: unreadable inputs are named in a warning ---
# Unreadable CVT inputs are skipped by the CVT report with a warning that names the file.
def test_unreadable_cvt_runs_csv_is_named_in_a_warning(tmp_path):
    exp = tmp_path / "results" / "cvt_mde"
    exp.mkdir(parents=True)
    (exp / "resolved_config.yaml").write_text("family: cvt\nexperiment: cvt_mde\n")
    (exp / "runs.csv").write_bytes(b"\xff\xfe\x00 not text")
    warnings: list[str] = []
    assert write_cvt_report(tmp_path / "results", tmp_path / "out", warnings=warnings) == []
    assert warnings == ["cvt_mde: runs.csv unreadable (UnicodeDecodeError); not used for the CVT tables"]


def test_unreadable_resolved_config_is_named_in_a_warning(tmp_path):
    exp = tmp_path / "results" / "cvt_mde"
    exp.mkdir(parents=True)
    (exp / "resolved_config.yaml").write_text("family: [cvt\n")
    warnings: list[str] = []
    assert write_cvt_report(tmp_path / "results", tmp_path / "out", warnings=warnings) == []
    assert len(warnings) == 1 and warnings[0].startswith("cvt_mde: resolved_config.yaml unreadable (")


def _cvt_folder(tmp_path):
    exp = tmp_path / "results" / "cvt_mde"
    exp.mkdir(parents=True)
    (exp / "resolved_config.yaml").write_text("family: cvt\nexperiment: cvt_mde\n")
    return exp


def test_a_fifo_in_place_of_a_cvt_file_is_named_and_never_opened(tmp_path):
    """A FIFO in place of runs.csv or resolved_config.yaml used to block the CVT report (read
    with pandas / read_text): the bounded loader refuses it before opening it."""
    import os

    exp = _cvt_folder(tmp_path)
    os.mkfifo(exp / "runs.csv")
    warnings: list[str] = []
    assert write_cvt_report(tmp_path / "results", tmp_path / "out", warnings=warnings) == []
    assert warnings == ["cvt_mde: runs.csv unreadable (is a FIFO (named pipe), expected a regular file); "
                        "not used for the CVT tables"], warnings
    (exp / "runs.csv").unlink()
    (exp / "resolved_config.yaml").unlink()
    os.mkfifo(exp / "resolved_config.yaml")
    warnings = []
    assert write_cvt_report(tmp_path / "results", tmp_path / "out", warnings=warnings) == []
    assert len(warnings) == 1 and "FIFO" in warnings[0] and warnings[0].startswith(
        "cvt_mde: resolved_config.yaml unreadable ("), warnings


def test_a_damaged_mde_npz_gives_no_front(tmp_path):
    """A cut or key-less npz of an MDE run is no front (np.load raised out of the CVT report)."""
    import numpy as np
    import pandas as pd

    from motorde.families.cvt.report import _mde_fronts

    exp = _cvt_folder(tmp_path)
    (exp / "runs").mkdir()
    keys = ["a" * 64, "b" * 64, "c" * 64]
    df = pd.DataFrame({"algorithm": "mde", "seed": [0, 1, 2], "run_key": keys})
    good = exp / "runs" / f"mde__v__s000__{keys[0][:12]}.npz"
    np.savez(good, front_J=np.ones((2, 2)), front_X=np.zeros((2, 3)))
    (exp / "runs" / f"mde__v__s001__{keys[1][:12]}.npz").write_bytes(good.read_bytes()[:40])  # cut
    np.savez(exp / "runs" / f"mde__v__s002__{keys[2][:12]}.npz", other=np.ones(2))           # key-less
    fronts = _mde_fronts(exp, df)
    assert [s for s, _, _ in fronts] == [0] and fronts[0][1].shape == (2, 2)


# --- results with only some protocols ---
# The CVT report works on goal-attainment results that hold only some protocols: without the
# single_objective runs, Table I and W are skipped with a warning; without the Table II runs,
# claim D1 gets no verdict (0 of 0 runs converging is not "reproduced").
COMMITTED = ROOT / "results" / "cvt_goal_attainment"


def _subset(tmp_path: Path, keep: str) -> Path:
    if not (COMMITTED / "runs.csv").is_file():
        pytest.fail("the committed results/cvt_goal_attainment/runs.csv is missing")
    res = tmp_path / "results"
    exp = res / "cvt_goal_attainment"
    exp.mkdir(parents=True)
    # the committed folder holds runs.csv only; the shipped config, resolved, stands in as the runner's copy
    cfg = resolve_config(load_yaml(ROOT / "configs" / "cvt_goal_attainment.yaml"))
    (exp / "resolved_config.yaml").write_text(yaml.safe_dump(cfg, sort_keys=False))
    runs = pd.read_csv(COMMITTED / "runs.csv")
    sub = runs[runs["variant"].str.startswith(keep)]
    assert 0 < len(sub) < len(runs)
    sub.to_csv(exp / "runs.csv", index=False)
    return res


def test_without_single_objective_runs_table_I_is_skipped_with_a_warning(tmp_path):
    warnings: list[str] = []
    written: list[Path] = []
    claims = write_cvt_report(_subset(tmp_path, "table_II/"), tmp_path / "out", written=written, warnings=warnings)
    names = {c["claim"] for c in claims}
    assert "cvt_ga_start_sensitivity" in names and "cvt_W" not in names
    assert any("Table I and W not computed" in w for w in warnings)
    assert not any(p.stem == "cvt_table_I" for p in written) and any(p.stem == "cvt_table_II" for p in written)


def test_without_table_II_runs_D1_has_no_verdict(tmp_path):
    warnings: list[str] = []
    claims = write_cvt_report(_subset(tmp_path, "random/"), tmp_path / "out", warnings=warnings)
    names = {c["claim"] for c in claims}
    assert "cvt_ga_start_sensitivity" not in names and "cvt_ga_random_starts" in names
