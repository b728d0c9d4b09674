"""REPORT.md gains the reading study's sections only when its outputs are in the results folder."""
from __future__ import annotations

import pandas as pd

from motorde.analysis.readings import report_sections


def test_claim_robustness_section_appears_with_its_table(tmp_path):
    assert report_sections(tmp_path, tmp_path / "report") == []
    (tmp_path / "readings").mkdir()
    pd.DataFrame([{"point": "default"}, {"point": "s01"}]).to_csv(tmp_path / "readings" / "design.csv", index=False)
    pd.DataFrame([{"claim": "C5", "points_tested": 2, "points_holding": 1,
                   "factors_that_decide": "survival=j1 (1 pair)"}]).to_csv(
        tmp_path / "readings" / "claim_robustness.csv", index=False)
    md = "\n".join(report_sections(tmp_path, tmp_path / "report"))
    assert "## Reading robustness" in md and "2 design points" in md
    assert "| C5 | 2 | 1 | survival=j1 (1 pair) |" in md
    assert "Fitted reading" not in md   # no results/paper_fit here
