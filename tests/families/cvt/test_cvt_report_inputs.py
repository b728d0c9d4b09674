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
