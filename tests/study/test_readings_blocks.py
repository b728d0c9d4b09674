"""Factors of two families form two blocks: each has its own designs, the other block stays at its
defaults (sharing the default reading's runs), and the CVT block decides claim D1."""
from __future__ import annotations

import os

import pandas as pd
import pytest

from motorde_cli.readings_cmd import run_study
from tests.helpers import tiny_study

CVT = ["cvt_ode_failure", "cvt_objective_space"]


@pytest.fixture(scope="module")
def design(tmp_path_factory):
    folder = tmp_path_factory.mktemp("blocks")
    run_study(tiny_study(folder, seeds=1, cvt_factors=CVT), jobs=1, until="followup", say=lambda m: None)
    return folder, pd.read_csv(folder / "readings" / "design.csv")


def test_each_block_varies_only_its_factors(design):
    _, d = design
    dc, cvt = d[d["block"] == "dc_motor"], d[d["block"] == "cvt"]
    assert len(dc[dc["phase"] == "screening"]) == 4 and len(cvt[cvt["phase"] == "screening"]) == 4
    assert (dc[[f"code_{c}" for c in CVT]] == -1).all().all()
    assert (cvt[["code_survival", "code_filter_kind"]] == -1).all().all()
    assert set(cvt["point"].str[0]) == {"c", "g"} and set(dc["point"].str[0]) == {"s", "f"}


def test_the_other_block_shares_the_default_readings_runs(design):
    folder, d = design
    pts = folder / "readings" / "points"
    for rec in d.itertuples():
        if rec.block == "cvt":
            assert os.readlink(pts / rec.point / "exp1") == os.readlink(pts / "default" / "exp1")
        if rec.block == "dc_motor":
            assert os.readlink(pts / rec.point / "cvt") == os.readlink(pts / "default" / "cvt")


def test_d1_is_scored_at_every_point(design):
    folder, d = design
    assert d["verdict_D1"].notna().all() and d["stat_D1"].between(0, 10).all()
    rob = pd.read_csv(folder / "readings" / "claim_robustness.csv").set_index("claim")
    # D1 is judged on the baseline and the CVT block's points: the DC points leave the CVT runs at
    # their default reading, so they are repeats of the baseline for it
    own = (d["block"] == "cvt") | (d["phase"] == "baseline")
    assert rob.loc["D1", "points_tested"] == int(own.sum()) < len(d)
