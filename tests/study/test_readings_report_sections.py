"""The report gains the reading study's sections only when its outputs are in the results folder,
and they are sections of the report document, so REPORT.md and index.html both show them."""
from __future__ import annotations

from pathlib import Path

import pandas as pd
import pytest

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


# --- docs/readings.md's results are the files' -----------------------------------------------------

ROOT = Path(__file__).resolve().parents[2]


def test_the_readings_doc_quotes_the_committed_results():
    """The results section of docs/readings.md is exactly what scripts/readings_doc.py writes from
    results/readings/ and results/paper_fit/report/: a number changed by hand, or results
    regenerated without the document, fails here."""
    from motorde.study.scoring import doc_block, results_markdown

    doc = ROOT / "docs" / "readings.md"
    expected = results_markdown(ROOT / "results" / "readings", ROOT / "results" / "paper_fit" / "report")
    assert doc_block(doc) == expected, "run `python scripts/readings_doc.py` (make readings does)"


def test_committed_readings_were_made_under_the_study_files_protocol():
    import json

    from motorde.study.design import load_study

    proto = ROOT / "results" / "readings" / "protocol.json"
    if not proto.is_file():  # outputs from before the protocol: the document says so instead
        from motorde.study.scoring import doc_block

        assert "made before the study had its protocol" in doc_block(ROOT / "docs" / "readings.md")
        return
    study = load_study(ROOT / "configs" / "readings" / "study.yaml")
    assert json.loads(proto.read_text())["hash"] == study.protocol_hash


def test_fill_doc_replaces_only_the_marked_section(tmp_path):
    from motorde.study.scoring import DOC_BEGIN, DOC_END, doc_block, fill_doc

    doc = tmp_path / "d.md"
    doc.write_text(f"# t\n\nbefore\n\n{DOC_BEGIN}\nold 1.23\n{DOC_END}\n\nafter\n")
    assert fill_doc(doc, "new 4.56") and doc_block(doc) == "new 4.56"
    assert doc.read_text().startswith("# t\n\nbefore") and doc.read_text().endswith("after\n")
    assert not fill_doc(doc, "new 4.56")
    doc.write_text("no markers")
    with pytest.raises(ValueError):
        fill_doc(doc, "x")


def test_a_factor_of_more_levels_has_a_label_per_level():
    """effects_figure draws one bar per level of such a factor, named factor=level: each gets its
    own 'default -> level' label."""
    from motorde.study.scoring import factor_labels

    d = pd.DataFrame({"dir_order": ["ranking", "pareto_crowding", "draw", "ranking"], "code_dir_order": [-1, 1, 3, -1],
                      "survival": ["pareto", "j1", "pareto", "j1"], "code_survival": [-1, 1, -1, 1]})
    labels = factor_labels(d, ["dir_order", "survival"])
    assert labels["dir_order=pareto_crowding"] == "dir_order: ranking → pareto_crowding"
    assert labels["dir_order=draw"] == "dir_order: ranking → draw"
    assert labels["survival"] == "survival: pareto → j1" and "dir_order" not in labels


def test_the_figure_shows_the_protocols_responses_in_the_study_and_the_report():
    from motorde.study.scoring import FIGURE_HOLDOUT, FIGURE_RESPONSES, figure_responses

    proto = {"fit": ["fit_loss"], "holdout": ["hold_t5_order"], "exploratory": {"exp4": ["hold_t5_order", "stat_C3"]}}
    shown = figure_responses(proto)
    assert shown[:3] == ["fit_loss", "hold_t5_order", "stat_C3"] and set(FIGURE_HOLDOUT) <= set(shown)
    assert len(shown) == len(set(shown))
    assert figure_responses(None) == list(FIGURE_RESPONSES)   # outputs from before the protocol
