"""The fidelity score (motorde/analysis/fidelity.py, docs/statistics.md): Spearman's rho against
scipy.stats.spearmanr, and each component on constructed summaries with a known answer."""
from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy import stats

from motorde.analysis import fidelity, published


@pytest.mark.parametrize("seed", range(6))
def test_spearman_matches_scipy_with_ties(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 15))
    a = rng.integers(0, 5, n).astype(float)  # few values: many ties
    b = a + rng.normal(0, 1.5, n)
    expected = stats.spearmanr(a, b).statistic
    assert fidelity.spearman(a, b) == pytest.approx(expected, abs=1e-12)


def test_spearman_extremes_and_degenerate():
    assert fidelity.spearman([1, 2, 3], [10, 20, 30]) == pytest.approx(1.0)
    assert fidelity.spearman([1, 2, 3], [3, 2, 1]) == pytest.approx(-1.0)
    assert math.isnan(fidelity.spearman([1], [2]))
    assert math.isnan(fidelity.spearman([1, 1, 1], [1, 2, 3]))


def _summaries(factor: float, nds_factor: float = 1.0, skip=(), garbled_value=None):
    """Ours = factor x paper for every published row of Tables 2-5."""
    out = {}
    for tname in published.PERFORMANCE_TABLES:
        pub = published.performance_table(tname)
        if pub["experiment"] in skip:
            continue
        for r in pub["rows"]:
            alg = r.get("algorithm", "mde")
            mean = factor * r["mean"]
            if garbled_value is not None and r.get("flags") and set(r["flags"]) & fidelity.GARBLED_FLAGS:
                mean = garbled_value
            nds = nds_factor * r["mean_nds"] if r.get("mean_nds") else float("nan")
            out[(pub["experiment"], alg, r["variant"])] = SimpleNamespace(n_runs=30, mean=mean, mean_nds=nds)
    return out


CLAIMS = [{"claim": "C1", "verdict": "reproduced"}, {"claim": "C2", "verdict": "partly reproduced"},
          {"claim": "C3", "verdict": "not reproduced"}, {"claim": "C4", "verdict": "reproduced"},
          {"claim": "C5", "verdict": "not tested"}, {"claim": "C6", "verdict": "partly reproduced"},
          {"claim": "cvt_W", "verdict": "reproduced"}]  # not a DC-motor claim: not counted


def test_a_uniform_factor_gives_its_log_and_the_paper_order():
    sc = fidelity.score(_summaries(2.0, nds_factor=3.0), CLAIMS)
    lr, n = sc["log_ratio"]
    assert lr == pytest.approx(math.log(2.0))
    n_rows = sum(len(published.performance_table(t)["rows"]) for t in published.PERFORMANCE_TABLES)
    assert n == n_rows - 3 and sc["garbled_left_out"] == 3  # Table 4's three garbled rows
    assert all(rho == pytest.approx(1.0) for t, (rho, _) in sc["spearman"].items() if t != "table5")
    rho5, m5 = sc["spearman"]["table5"]  # two rows: not computed (fidelity.MIN_ROWS)
    assert m5 == 2 and math.isnan(rho5)
    assert sc["nds_ratio"] == (pytest.approx(3.0), 9)
    assert (sc["claims_reproduced"], sc["claims_partly"], sc["claims_tested"]) == (2, 2, 5)


def test_garbled_rows_do_not_count():
    sc = fidelity.score(_summaries(0.5, garbled_value=1e6), CLAIMS)
    assert sc["log_ratio"][0] == pytest.approx(math.log(2.0))
    assert sc["spearman"]["table4"][0] == pytest.approx(1.0)


def test_median_not_mean_of_the_log_ratios():
    s = _summaries(1.0)
    for key in list(s)[:3]:  # three rows 10x off: the median stays 0
        s[key] = SimpleNamespace(n_runs=30, mean=10 * s[key].mean, mean_nds=s[key].mean_nds)
    assert fidelity.score(s, CLAIMS)["log_ratio"][0] == pytest.approx(0.0)


def test_a_missing_experiment_has_no_rows_and_no_rho():
    sc = fidelity.score(_summaries(1.0, skip=("exp3",)), CLAIMS)
    rho, m = sc["spearman"]["table4"]
    assert math.isnan(rho) and m == 0
    assert sc["spearman"]["table2"][0] == pytest.approx(1.0)


def test_fewer_than_four_rows_are_not_computed():
    s = {k: v for k, v in _summaries(2.0, nds_factor=3.0).items() if k[0] == "exp1"}
    keep = list(s)[:3]  # three rows of Table 2, their log ratio, order and front sizes
    sc = fidelity.score({k: s[k] for k in keep}, CLAIMS)
    assert sc["log_ratio"][1] == 3 and math.isnan(sc["log_ratio"][0])
    assert sc["spearman"]["table2"][1] == 3 and math.isnan(sc["spearman"]["table2"][0])
    assert sc["nds_ratio"][1] == 3 and math.isnan(sc["nds_ratio"][0])
    sc4 = fidelity.score({k: s[k] for k in list(s)[:4]}, CLAIMS)  # four rows: computed
    assert sc4["log_ratio"][0] == pytest.approx(math.log(2.0)) and sc4["spearman"]["table2"][0] == pytest.approx(1.0)
    assert sc4["nds_ratio"][0] == pytest.approx(3.0)
    frame = fidelity.fidelity_frame(sc)
    assert (frame["meaning"].str.contains("fewer than 4 rows: not computed")).sum() >= 3


def test_reversed_order_is_minus_one():
    s = {}
    pub = published.performance_table("table2")
    means = [r["mean"] for r in pub["rows"]]
    for r in pub["rows"]:  # ours = 1 / paper: the order reversed exactly
        s[("exp1", "mde", r["variant"])] = SimpleNamespace(n_runs=30, mean=1.0 / r["mean"], mean_nds=np.nan)
    assert len(set(means)) == len(means)
    assert fidelity.score(s, CLAIMS)["spearman"]["table2"][0] == pytest.approx(-1.0)
