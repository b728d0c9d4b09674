"""The report gains the reading study's sections only when its outputs are in the results folder,
and they are sections of the report document, so REPORT.md and index.html both show them."""
from __future__ import annotations

import pandas as pd

from motorde.analysis.readings import report_sections
from motorde.analysis.report_doc import Document, to_markdown_document


def _study(tmp_path):
    (tmp_path / "readings").mkdir()
    pd.DataFrame([{"point": "default"}, {"point": "s01"}]).to_csv(tmp_path / "readings" / "design.csv", index=False)
    pd.DataFrame([{"claim": "C5", "points_tested": 2, "points_holding": 1,
                   "factors_that_decide": "survival=j1 (1 pair)"}]).to_csv(
        tmp_path / "readings" / "claim_robustness.csv", index=False)


def test_no_study_no_section(tmp_path):
    assert report_sections(tmp_path, tmp_path / "report") == []


def test_claim_robustness_section_appears_with_its_table(tmp_path):
    _study(tmp_path)
    secs = report_sections(tmp_path, tmp_path / "report")
    assert [s.title for s in secs] == ["Reading robustness"]   # no results/paper_fit here
    assert [t.name for t in secs[0].tables] == ["reading_robustness"]
    md = to_markdown_document(Document("r", secs, tmp_path / "report"))
    assert "## Reading robustness" in md and "2 design points" in md
    assert "| C5 | 2 | 1 | survival=j1 (1 pair) |" in md


def test_main_effects_figure_is_copied_into_the_report(tmp_path):
    _study(tmp_path)
    for ext in (".png", ".pdf"):
        (tmp_path / "readings" / f"main_effects{ext}").write_bytes(b"fig" + ext.encode())
    out = tmp_path / "report"
    secs = report_sections(tmp_path, out)
    fig = secs[0].figures[0].path
    assert fig == out / "figures" / "readings_main_effects.png"
    assert fig.read_bytes() == b"fig.png" and fig.with_suffix(".pdf").read_bytes() == b"fig.pdf"
    md = to_markdown_document(Document("r", secs, out))
    assert "](figures/readings_main_effects.png)" in md


def test_the_text_does_not_depend_on_where_the_report_is_written(tmp_path):
    # `motorde stats results/ --out X` must give the committed report for any X (fresh-clone test)
    _study(tmp_path)
    texts = {out: report_sections(tmp_path, out)[0].text for out in (tmp_path / "report", tmp_path / "a" / "b" / "c")}
    a, b = texts.values()
    assert a == b and f"`{tmp_path.name}/readings/design.csv`" in a[0]
