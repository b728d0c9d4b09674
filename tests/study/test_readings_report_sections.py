"""The report gains the reading study's sections only when its outputs are in the results folder,
and they are sections of the report document, so REPORT.md and index.html both show them."""
from __future__ import annotations

import pandas as pd

from motorde.study.scoring import RESPONSE_NAMES, report_sections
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


def test_main_effects_figure_is_drawn_from_effects_csv_with_readable_names(tmp_path):
    _study(tmp_path)
    pd.DataFrame([{"point": "default", "phase": "baseline", "survival": "pareto", "code_survival": -1},
                  {"point": "s01", "phase": "screening", "survival": "j1", "code_survival": 1}]).to_csv(
        tmp_path / "readings" / "design.csv", index=False)
    pd.DataFrame([{"phase": "screening", "factor": "survival", "response": r, "effect": e}
                  for r, e in (("fit_loss", -0.2), ("stat_C1", 0.5), ("fid_nds_ratio", 0.1))]).to_csv(
        tmp_path / "readings" / "effects.csv", index=False)
    (tmp_path / "readings" / "main_effects.png").write_bytes(b"the study's own figure, not copied")
    out = tmp_path / "report"
    captured = {}
    import matplotlib.figure

    original = matplotlib.figure.Figure.savefig

    def spy(fig, *a, **k):
        captured["texts"] = [ax.get_title() for ax in fig.axes] + [t.get_text() for ax in fig.axes
                                                                   for t in ax.get_yticklabels()]
        return original(fig, *a, **k)

    matplotlib.figure.Figure.savefig = spy
    try:
        secs = report_sections(tmp_path, out)
    finally:
        matplotlib.figure.Figure.savefig = original
    fig = secs[0].figures[0].path
    assert fig == out / "figures" / "readings_main_effects.png" and fig.read_bytes()[:4] == b"\x89PNG"
    assert fig.with_suffix(".pdf").is_file()
    titles = [t for t in captured["texts"] if t]
    assert RESPONSE_NAMES["fit_loss"] in titles and RESPONSE_NAMES["stat_C1"] in titles
    assert not any("fid_nds_ratio" in t or RESPONSE_NAMES["fid_nds_ratio"] in t for t in titles)  # not a main response
    assert "survival: pareto → j1" in titles
    md = to_markdown_document(Document("r", secs, out))
    assert "](figures/readings_main_effects.png)" in md


def test_the_text_does_not_depend_on_where_the_report_is_written(tmp_path):
    # `motorde stats results/ --out X` must give the committed report for any X (fresh-clone test)
    _study(tmp_path)
    texts = {out: report_sections(tmp_path, out)[0].text for out in (tmp_path / "report", tmp_path / "a" / "b" / "c")}
    a, b = texts.values()
    assert a == b and f"`{tmp_path.name}/readings/design.csv`" in a[0]
