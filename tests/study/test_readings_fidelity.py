"""The fit loss (and the fidelity parts it is reported with) on constructed summaries: the paper
itself, the paper doubled, a missing variant."""
from __future__ import annotations

import math

import numpy as np

from motorde.analysis import published
from motorde.study.scoring import DAMAGED_FLAGS, fidelity_parts
from motorde.analysis.statistics import Summary


def _summaries(scale: float) -> dict:
    out = {}
    for t in published.PERFORMANCE_TABLES:
        pub = published.performance_table(t)
        for r in pub["rows"]:
            key = (pub["experiment"], r.get("algorithm", pub.get("algorithm", "mde")), r["variant"])
            out[key] = Summary(30, 0, scale * r["mean"], scale * r["std"], 0.0, scale * r["best"],
                               scale * r["worst"], scale * r.get("mean_nds", np.nan))
    return out


def test_the_papers_own_values_score_perfectly():
    f = fidelity_parts(_summaries(1.0), [{"claim": "C1", "verdict": "reproduced"}])
    assert f["fit_loss"] == 0.0 and f["fid_log_mean"] == 0.0 and f["fid_nds_ratio"] == 1.0
    assert f["exp1_within"] == 9 and f["fid_claims_reproduced"] == 1
    assert all(math.isclose(f[f"fid_spearman_{t}"], 1.0) for t in ("table2", "table3", "table4", "table5"))


def test_doubled_values_cost_log_2_per_cell_and_keep_the_order():
    f = fidelity_parts(_summaries(2.0), [])
    assert math.isclose(f["fit_loss"], math.log(2)) and math.isclose(f["fid_log_mean"], math.log(2))
    assert f["exp1_within"] == 0 and math.isclose(f["fid_spearman_table2"], 1.0)


def test_a_missing_variant_costs_the_cap_in_the_fit():
    s = _summaries(1.0)
    s[("exp1", "mde", "rand/2/dir")] = Summary(0, 0, np.nan, np.nan, np.nan, np.nan, np.nan, np.nan)
    cells = sum(1 for t in ("table2", "table3") for r in published.performance_table(t)["rows"]
                if not DAMAGED_FLAGS & set(r.get("flags", []) or [])
                for c in ("mean", "std", "best", "worst", "mean_nds") if c in r)
    f = fidelity_parts(s, [])
    assert math.isclose(f["fit_loss"], 5 * math.log(100) / cells)   # its 5 cells at the log(100) cap
