"""The side-by-side report of two results folders (old and new random stream): flips marked by
the rules of motorde.analysis.stream_robustness, on hand-made tables."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

from motorde.analysis import stream_robustness as sr
from motorde.core.errors import UserError


def _folder(name: str, verdicts: dict, t2: list[dict], t8: list[dict]) -> sr.Folder:
    claims = pd.DataFrame([{"paper": "DC", "claim": c, "statement": f"statement {c}", "verdict": v}
                           for c, v in verdicts.items()])
    tables = {n: None for n in sr.STAT_TABLES + sr.TEST_TABLES}
    tables["table2_exp1"] = pd.DataFrame(t2)
    tables["table8_wilcoxon"] = pd.DataFrame(t8)
    return sr.Folder(Path(name), claims, tables)


def _t2(mean_a: float, mean_b: float) -> list[dict]:
    return [{"variant": "a", "diverged": 0, "mean": mean_a, "mean (paper)": 0.2, "std": 0.1, "std (paper)": 0.1,
             "best": 0.1, "best (paper)": 0.3, "worst": 0.5, "worst (paper)": 0.4, "mean_nds": 5.0,
             "mean_nds (paper)": None},
            {"variant": "b", "diverged": 1, "mean": mean_b, "mean (paper)": 0.3, "std": 0.2, "std (paper)": 0.1,
             "best": 0.1, "best (paper)": 0.3, "worst": 0.5, "worst (paper)": 0.4, "mean_nds": 5.0,
             "mean_nds (paper)": 4.0}]


def _t8(p_nsga: float, rp_pso: float) -> list[dict]:
    return [{"comparison": "a vs exp4:nsga2", "R+": 400.0, "R-": 65.0, "p": p_nsga},
            {"comparison": "a vs exp4:pso", "R+": rp_pso, "R-": 465.0 - rp_pso, "p": 0.05}]


OLD = _folder("old", {"C1": "reproduced", "C5": "not reproduced"}, _t2(0.25, 0.4), _t8(0.001, 400.0))
NEW = _folder("new", {"C1": "partly reproduced", "C5": "not reproduced"}, _t2(0.15, 0.45), _t8(0.02, 100.0))


def test_claim_flips_are_verdict_changes():
    rows = {r["claim"]: r for r in sr.claim_rows(OLD, NEW)}
    assert rows["C1"]["flip"] and (rows["C1"]["old"], rows["C1"]["new"]) == ("reproduced", "partly reproduced")
    assert not rows["C5"]["flip"]


def test_a_claim_in_one_folder_only_is_not_compared():
    # a folder without an experiment says nothing about the stream: no flip, named apart
    new = _folder("new", {"C1": "reproduced"}, _t2(0.25, 0.4), _t8(0.001, 400.0))
    rows = {r["claim"]: r for r in sr.claim_rows(OLD, new)}
    assert not rows["C5"]["flip"] and not rows["C5"]["compared"] and rows["C5"]["new"] == "absent"
    text = sr.markdown(OLD, new)
    assert "**1 of 1 claim verdicts are the same" in text and "Not compared (in one folder only): DC C5." in text


def test_a_statistic_flips_when_it_crosses_the_papers_value():
    rows = {r["variant"]: r for r in sr.stat_rows("table2_exp1", OLD, NEW)}
    assert rows["a"]["mean"] == (0.25, 0.15, True)      # above the paper's 0.2, then below
    assert rows["b"]["mean"] == (0.4, 0.45, False)      # above 0.3 both times
    assert rows["a"]["mean_nds"][2] is False            # no paper value: nothing to cross
    assert rows["a"]["rank"] == (1.0, 1.0) and rows["b"]["diverged"] == (1, 1)


def test_a_comparison_flips_on_its_claims_level_or_its_winner():
    rows = {r["comparison"]: r for r in sr.test_rows("table8_wilcoxon", OLD, NEW)}
    nsga, pso = rows["a vs exp4:nsga2"], rows["a vs exp4:pso"]
    assert nsga["alpha"] == 0.01 and nsga["flip"]        # p 0.001 -> 0.02 crosses C3's 0.01
    assert pso["alpha"] == 0.10 and pso["flip"]          # same p, but the winner changed
    same = sr.test_rows("table8_wilcoxon", OLD, OLD)
    assert not any(r["flip"] for r in same)


def test_markdown_names_the_fragile_claims_and_marks_the_flips():
    text = sr.markdown(OLD, NEW)
    assert "**1 of 2 claim verdicts are the same under both streams**; fragile" in text
    assert "DC C1" in text and "reproduced → partly reproduced" not in text  # verdicts sit in two columns
    assert "| a | 0.2500 → 0.1500 **flip** |" in text
    assert "Tables 2-5: 1 of 10 statistics cross the paper's value" in text
    assert "Tables 6-8: 2 of 2 comparisons change winner or significance" in text
    assert "table6_wilcoxon" not in text  # absent in both folders: no section
    assert "none flips" in sr.markdown(OLD, OLD)


def test_write_into_replaces_only_the_marked_section(tmp_path):
    doc = tmp_path / "doc.md"
    begin, end = sr.MARKERS
    doc.write_text(f"head\n{begin}\nold text\n{end}\ntail\n")
    sr.write_into(doc, "new text\n")
    assert doc.read_text() == f"head\n{begin}\nnew text\n{end}\ntail\n"
    (tmp_path / "plain.md").write_text("no markers\n")
    with pytest.raises(UserError, match="lacks the markers"):
        sr.write_into(tmp_path / "plain.md", "x")


def test_docs_reproduction_has_the_markers():
    text = (Path(__file__).resolve().parents[2] / "docs" / "reproduction.md").read_text()
    begin, end = sr.MARKERS
    assert text.count(begin) == 1 and text.count(end) == 1 and text.index(begin) < text.index(end)


def test_a_missing_folder_is_one_line(tmp_path):
    with pytest.raises(UserError, match="not a folder"):
        sr.load(tmp_path / "absent")
