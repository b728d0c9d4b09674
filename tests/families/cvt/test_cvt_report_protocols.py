"""The CVT report works on goal-attainment results that hold only some protocols: without the
single_objective runs, Table I and W are skipped with a warning; without the Table II runs,
claim D1 gets no verdict (0 of 0 runs converging is not "reproduced")."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest
import yaml

from motorde.families.cvt.report import write_cvt_report
from motorde.runner.config import load_yaml, resolve_config

ROOT = Path(__file__).resolve().parents[3]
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
