"""The fit loss (and the fidelity parts it is reported with) and the hold-out responses on
constructed summaries and comparisons: the paper itself, the paper doubled, a missing variant,
rows of Tables 5-8 changed one at a time."""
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
    assert all(math.isclose(f[f"fid_spearman_{t}"], 1.0) for t in ("table2", "table3", "table4"))
    assert "fid_spearman_table5" not in f   # two rows: never a rank correlation (fidelity.MIN_ROWS)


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


# --- hold-out responses ---------------------------------------------------------------------------

from types import SimpleNamespace  # noqa: E402

from motorde.analysis import claims  # noqa: E402
from motorde.study.scoring import table45_holdout, table_agreement  # noqa: E402


class _Exp:
    """What the hold-out verdicts read of an experiment: its runs by algorithm and variant."""

    def __init__(self, pairs):
        import pandas as pd

        self.runs = pd.DataFrame([{"algorithm": a, "variant": v} for a, v in pairs])

    def select(self, algorithm):
        return self.runs[self.runs["algorithm"] == algorithm]


def _experiments():
    mde = [("mde", v) for v in claims.paper_variants()]
    return {"exp1": _Exp(mde), "exp2": _Exp(mde), "exp3": _Exp(mde), "exp4": _Exp([("nsga2", "nsga2"), ("pso", "pso")])}


def _comps(change: dict | None = None, n: int = 30):
    """The paper's Tables 6-8 as comparisons; ``change``: {(table, variant, against): (R+, R-, p)}."""
    out = {}
    for t in ("table6", "table7", "table8"):
        rows = []
        for r in claims.recs_from_paper(t):
            rp, rm, p = (change or {}).get((t, r.variant, r.against), (r.r_plus, r.r_minus, r.p))
            against = {"experiment": r.against, "algorithm": "mde"} if r.against.startswith("exp") else \
                {"experiment": "exp4", "algorithm": r.against}
            rows.append(SimpleNamespace(variant=r.variant, against=against, p_holm=p,
                                        test=SimpleNamespace(method="exact", r_plus=rp, r_minus=rm, p=p, n_used=n)))
        out[t] = rows
    return out


def test_the_papers_own_tables_agree_everywhere():
    a = table_agreement(_comps(), _experiments())
    assert (a["hold_t68_agree"], a["hold_t68_direction"], a["n_t68_testable"]) == (36, 36, 36)
    assert a["hold_t6_agree"] == a["hold_t7_agree"] == a["hold_t8_agree"] == a["hold_t8_pso_agree"] == 1.0
    assert a["verdict_T6"] == a["verdict_T7"] == a["verdict_T8"] == claims.REPRODUCED


def test_a_row_agrees_only_with_the_papers_direction_and_significance():
    # rand/1/bin vs PSO: the paper 304/161, p 0.1459, not significant at 0.10 -> ours significant disagrees
    sig = _comps({("table8", "rand/1/bin", "pso"): (400.0, 65.0, 0.0002)})
    a = table_agreement(sig, _experiments())
    assert a["hold_t68_agree"] == 35 and a["hold_t68_direction"] == 36 and a["verdict_T8"] == claims.PARTLY
    assert math.isclose(a["hold_t8_pso_agree"], 8 / 9)
    # rand/1/exp vs PSO: the paper's p = 0.0803 counts as significant at 0.10 (its 77.77 %)
    a = table_agreement(_comps({("table8", "rand/1/exp", "pso"): (318.0, 147.0, 0.09)}), _experiments())
    assert a["hold_t68_agree"] == 36
    # Table 8 against NSGA-II is judged at 0.007: p = 0.008 is not significant there
    a = table_agreement(_comps({("table8", "best/1/bin", "nsga2"): (350.0, 115.0, 0.008)}), _experiments())
    assert a["hold_t68_agree"] == 35
    # significant the other way: the row is reversed, and so is its table's verdict
    a = table_agreement(_comps({("table6", "best/1/bin", "exp2"): (0.0, 465.0, 1.9e-9)}), _experiments())
    assert a["verdict_T6"] == claims.REVERSED and a["hold_t68_direction"] == 35
    assert math.isclose(a["hold_t6_agree"], 8 / 9)


def test_untestable_rows_are_not_counted_and_missing_runs_are_named():
    # 5 pairs: min p 0.0625, so only Table 8's PSO rows (alpha 0.10) can be tested
    a = table_agreement(_comps(n=5), _experiments())
    assert a["n_t68_testable"] == 9 and a["hold_t68_agree"] == 9 and math.isnan(a["hold_t6_agree"])
    assert a["verdict_T6"].startswith(claims.NOT_TESTED + ": no row testable")
    exps = _experiments()
    exps["exp2"] = _Exp([("mde", v) for v in claims.paper_variants()[:8]])
    assert table_agreement(_comps(), exps)["verdict_T6"] == f"{claims.NOT_TESTED}: missing exp2 variant rand/2/dir"


def test_table_5_order_and_cells():
    h = table45_holdout(_summaries(1.0), _experiments())
    assert h["hold_t5_order"] == 1.0 and h["hold_t5_loss"] == 0.0 and h["verdict_T5"] == claims.REPRODUCED
    assert h["hold_log_t45"] == 0.0 and math.isclose(h["hold_spearman_t4_all"], 1.0)
    s = _summaries(1.0)
    n, p = s[("exp4", "nsga2", "nsga2")], s[("exp4", "pso", "pso")]
    s[("exp4", "nsga2", "nsga2")], s[("exp4", "pso", "pso")] = p, n   # the two rows swapped: the order reversed
    h = table45_holdout(s, _experiments())
    assert h["hold_t5_order"] == -1.0 and h["verdict_T5"] == claims.NOT_REPRODUCED
    assert h["hold_t5_loss"] > 1.0
    h2 = table45_holdout(_summaries(2.0), _experiments())   # the order kept, both means out of [0.8, 1.25]
    assert h2["hold_t5_order"] == 1.0 and h2["verdict_T5"] == claims.PARTLY
    assert math.isclose(h2["hold_log_t45"], math.log(2)) and math.isclose(h2["hold_t5_loss"], math.log(2))
