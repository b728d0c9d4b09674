"""Pairwise tests of `motorde compare`: paired by seed when the seeds match, rank-sum (said so) when not."""
import numpy as np
import pytest
import pandas as pd
from scipy import stats

from motorde.analysis import compare, compare_output


def _runs(experiment, seeds, values):
    return pd.DataFrame({"experiment": experiment, "point": "", "algorithm": "mde", "variant": "rand/1/bin",
                         "seed": seeds, "mean_abs_error": values, "base_seed": np.nan})


def test_different_seeds_fall_back_to_rank_sum():
    rng = np.random.default_rng(3)
    a, b = rng.normal(1.0, 0.1, 10), rng.normal(1.2, 0.1, 8)
    frame = pd.concat([_runs("A", range(10), a), _runs("B", range(10, 18), b)], ignore_index=True)
    res = compare.compare(frame, by="experiment", n_boot=100, test="nonparametric")
    (p,) = res.pairwise
    assert p.test == "rank-sum" and p.pairs == 0
    assert "seeds differ" in p.why_unpaired and "only A: 0-9" in p.why_unpaired
    assert np.isclose(p.p, stats.mannwhitneyu(a, b, alternative="two-sided").pvalue)
    assert "UNPAIRED" in "\n".join(compare_output.terminal_lines(res))


def test_same_seeds_are_paired():
    rng = np.random.default_rng(4)
    a = rng.normal(1.0, 0.1, 12)
    frame = pd.concat([_runs("A", range(12), a), _runs("B", range(12), a + rng.normal(0.05, 0.05, 12))])
    (p,) = compare.compare(frame, by="experiment", n_boot=100, test="nonparametric").pairwise
    assert p.test == "signed-rank" and p.pairs == 12 and p.why_unpaired == ""


def test_lower_is_better_orientation_of_a12():
    frame = pd.concat([_runs("A", range(5), [1.0] * 5), _runs("B", range(5), [2.0] * 5)])
    (low,) = compare.compare(frame, by="experiment", n_boot=100).pairwise
    (high,) = compare.compare(frame, by="experiment", lower_is_better=False, n_boot=100).pairwise
    assert (low.a12, low.r_plus) == (1.0, 15.0)   # A always has the smaller value
    assert (high.a12, high.r_plus) == (0.0, 0.0)


def test_deterministic_baseline_gets_a_one_sample_test_outside_the_holm_family():
    """30 runs all below a one-run baseline: the one-sample signed-rank p is 2 / 2**30 (scipy), where a
    rank sum of 30 values against 1 could not go below 2 / 31; and Holm runs over the pairwise rows only."""
    rng = np.random.default_rng(6)
    a, b = rng.normal(0.40, 0.03, 30), rng.normal(0.45, 0.03, 30)
    frame = pd.concat([_runs("E", range(30), a).assign(variant="A"), _runs("E", range(30), b).assign(variant="B"),
                       _runs("E", [0], [0.869]).assign(algorithm="nominal", variant="nominal")], ignore_index=True)
    res = compare.compare(frame, by="variant", n_boot=100, test="nonparametric")
    rows = {(p.first, p.second): p for p in res.pairwise}
    base = rows[("A", "nominal")]
    assert base.family == "baseline" and base.test == "one-sample signed-rank"
    assert base.p == pytest.approx(stats.wilcoxon(0.869 - a, method="exact").pvalue) == pytest.approx(2 / 2 ** 30)
    assert base.a12 == 1.0 and base.cliffs_delta == 1.0 and base.shift[0] > 0
    pair = rows[("A", "B")]
    assert pair.family == "pairwise" and pair.p_holm == pytest.approx(pair.p)  # a family of one
    assert (rows[("B", "nominal")].p_holm, base.p_holm) == (pytest.approx(2 * base.p),) * 2  # Holm over 2 baseline rows
    summ = res.summary.set_index("group")
    assert bool(summ.loc["nominal", "deterministic"]) and not bool(summ.loc["A", "deterministic"])
    assert summ.loc["A", "IQR"] == pytest.approx(np.subtract(*np.quantile(a, [0.75, 0.25])))
    assert summ.loc["A", "std"] == pytest.approx(a.std(ddof=1))
    text = "\n".join(compare_output.terminal_lines(res))
    assert "nominal*" in text and "Holm (baseline)" in text and "±" in text


def test_auto_test_is_parametric_on_normal_data_and_says_so():
    rng = np.random.default_rng(7)
    vals = {g: rng.normal(m, 0.05, 20) for g, m in (("A", 1.0), ("B", 1.05), ("C", 1.1))}
    frame = pd.concat([_runs("E", range(20), v).assign(variant=g) for g, v in vals.items()], ignore_index=True)
    res = compare.compare(frame, by="variant", n_boot=100)
    (f,) = res.friedman
    assert f.test == "repeated-measures ANOVA" and f.posthoc_name == "Tukey HSD"
    assert {p.test for p in res.pairwise} == {"paired t"}
    p = next(p for p in res.pairwise if (p.first, p.second) == ("A", "B"))
    assert p.p == pytest.approx(stats.ttest_rel(vals["B"], vals["A"]).pvalue)
    np.testing.assert_allclose(f.posthoc.to_numpy(), stats.tukey_hsd(*vals.values()).pvalue)
    assert "parametric tests" in compare_output.summary_text(res)[0]
    skewed = frame.assign(mean_abs_error=np.exp(8 * frame["mean_abs_error"]) ** 3)
    res = compare.compare(skewed, by="variant", n_boot=100)
    assert res.friedman[0].test == "Friedman" and not res.choices["E"].parametric


def test_latex_table_marks_against_the_reference():
    rng = np.random.default_rng(9)
    frame = pd.concat([_runs("E", range(12), rng.normal(m, 0.01, 12)).assign(variant=g, point=pt)
                       for pt in ("x=1", "x=2") for g, m in (("A", 1.0), ("B", 1.2), ("C", 1.0 + 1e-4))],
                      ignore_index=True)
    res = compare.compare(frame, by="variant", n_boot=100, test="nonparametric")
    tex, table = compare_output.latex_table(res, reference="B")
    assert "\\mathbf{" in tex and "signed-rank" in tex.split("\\caption{")[1].split("}\n")[0]
    assert table.set_index("stratum").loc["+/-/=", "A"] == "2/0/0"   # A beats B at both points
    assert "*" in table.set_index("stratum").loc["x=1", "A"] or "*" in table.set_index("stratum").loc["x=1", "C"]
    with pytest.raises(compare.UserError):
        compare_output.latex_table(res, reference="Z")
