"""Calibrated constants (configs/cvt_mde.yaml) against the paper's Table IV: targets of issue 5."""
import numpy as np
import pytest

from motorde.runner.config import load_yaml, resolve_config
from motorde.families.cvt.family import make_problem, published


@pytest.fixture(scope="module")
def table_iv():
    cfg = resolve_config(load_yaml("configs/cvt_mde.yaml"))
    pub = published()["table_IV"]
    X = np.array([r["p"] for r in pub]); Y = np.array([r["phi"] for r in pub])
    ev = make_problem(cfg).evaluate(X)
    held = np.arange(len(pub)) % 2 == 1  # 1-based rows 2, 4, ..., 28 were not fitted
    return ev, Y, held


def test_held_out_median_error_phi1_at_most_1_percent(table_iv):
    ev, Y, held = table_iv
    assert np.median(np.abs(ev.J[held, 0] / Y[held, 0] - 1)) <= 0.01


def test_held_out_median_error_phi2_at_most_3_percent(table_iv):
    ev, Y, held = table_iv
    assert np.median(np.abs(ev.J[held, 1] / Y[held, 1] - 1)) <= 0.03


def test_all_table_iv_designs_feasible(table_iv):
    ev, _, _ = table_iv
    assert (ev.G <= 0).all()
