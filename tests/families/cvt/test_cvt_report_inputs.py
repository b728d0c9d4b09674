"""Unreadable CVT inputs are skipped by the CVT report with a warning that names the file."""
from __future__ import annotations

from motorde.families.cvt.report import write_cvt_report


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
