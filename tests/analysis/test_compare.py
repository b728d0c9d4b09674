"""``analysis.compare`` (what `motorde compare` computes): pairwise tests paired by seed when the seeds
match, rank-sum (said so) when not; the Friedman test and its Nemenyi post-hoc against scipy and
scikit-posthocs; Table 6's signed-rank results from the committed runs."""
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
import scikit_posthocs as sp
from scipy import stats

from motorde.analysis import compare, compare_output
from tests.helpers import compare_runs


def test_different_seeds_fall_back_to_rank_sum():
    rng = np.random.default_rng(3)
    a, b = rng.normal(1.0, 0.1, 10), rng.normal(1.2, 0.1, 8)
    frame = pd.concat([compare_runs("A", range(10), a), compare_runs("B", range(10, 18), b)], ignore_index=True)
    res = compare.compare(frame, by="experiment", n_boot=100, test="nonparametric")
    (p,) = res.pairwise
    assert p.test == "rank-sum" and p.pairs == 0
    assert "seeds differ" in p.why_unpaired and "only A: 0-9" in p.why_unpaired
    assert np.isclose(p.p, stats.mannwhitneyu(a, b, alternative="two-sided").pvalue)
    assert "UNPAIRED" in "\n".join(compare_output.terminal_lines(res))


def test_same_seeds_are_paired():
    rng = np.random.default_rng(4)
    a = rng.normal(1.0, 0.1, 12)
    frame = pd.concat([compare_runs("A", range(12), a), compare_runs("B", range(12), a + rng.normal(0.05, 0.05, 12))])
    (p,) = compare.compare(frame, by="experiment", n_boot=100, test="nonparametric").pairwise
    assert p.test == "signed-rank" and p.pairs == 12 and p.why_unpaired == ""


def test_lower_is_better_orientation_of_a12():
    frame = pd.concat([compare_runs("A", range(5), [1.0] * 5), compare_runs("B", range(5), [2.0] * 5)])
    (low,) = compare.compare(frame, by="experiment", n_boot=100).pairwise
    (high,) = compare.compare(frame, by="experiment", lower_is_better=False, n_boot=100).pairwise
    assert (low.a12, low.r_plus) == (1.0, 15.0)   # A always has the smaller value
    assert (high.a12, high.r_plus) == (0.0, 0.0)


def test_deterministic_baseline_gets_a_one_sample_test_outside_the_holm_family():
    """30 runs all below a one-run baseline: the one-sample signed-rank p is 2 / 2**30 (scipy), where a
    rank sum of 30 values against 1 could not go below 2 / 31; and Holm runs over the pairwise rows only."""
    rng = np.random.default_rng(6)
    a, b = rng.normal(0.40, 0.03, 30), rng.normal(0.45, 0.03, 30)
    frame = pd.concat([compare_runs("E", range(30), a).assign(variant="A"), compare_runs("E", range(30), b).assign(variant="B"),
                       compare_runs("E", [0], [0.869]).assign(algorithm="nominal", variant="nominal")], ignore_index=True)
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
    frame = pd.concat([compare_runs("E", range(20), v).assign(variant=g) for g, v in vals.items()], ignore_index=True)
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


# --- Friedman and Nemenyi against scipy and scikit-posthocs ---
# The Friedman test of `motorde compare` agrees with scipy.stats.friedmanchisquare on the same runs,
# and its Nemenyi post-hoc matrix is scikit-posthocs' on the same seed x group matrix.
RESULTS = Path(__file__).resolve().parents[2] / "results"


def _matrix(frame: pd.DataFrame, column: str) -> pd.DataFrame:
    return frame.pivot(index="seed", columns=column, values="mean_abs_error").sort_index()


def test_friedman_over_the_variants_of_exp1():
    frame, _ = compare.load_runs([RESULTS])
    res = compare.compare(compare.select(frame, "mean_abs_error", experiments=["exp1"]), by="variant", n_boot=100)
    (f,) = res.friedman
    assert f.excluded == ["oracle", "nominal"]  # the two baselines: one deterministic run each, too few seeds to block on
    runs = pd.read_csv(RESULTS / "exp1" / "runs.csv")
    m = _matrix(runs[runs["algorithm"] == "mde"], "variant")[f.groups]
    ref = stats.friedmanchisquare(*m.to_numpy().T)
    assert np.isclose(f.statistic, ref.statistic, rtol=1e-12)
    assert np.isclose(f.p, ref.pvalue, rtol=1e-9)
    np.testing.assert_allclose(f.posthoc.to_numpy(), sp.posthoc_nemenyi_friedman(m.to_numpy()).to_numpy(), rtol=1e-12)
    # mean ranks: rank 1 = smallest error in each seed
    np.testing.assert_allclose(list(f.mean_ranks.values()), m.rank(axis=1).mean().to_numpy())


def test_friedman_across_three_experiments_per_variant():
    frame, _ = compare.load_runs([RESULTS])
    sel = compare.select(frame, "mean_abs_error", experiments=["exp1", "exp2", "exp3"], algorithms=["mde"])
    res = compare.compare(sel, by="experiment", n_boot=100, test="nonparametric")
    assert len(res.friedman) == 9
    runs = pd.concat([pd.read_csv(RESULTS / e / "runs.csv") for e in ("exp1", "exp2", "exp3")])
    for f in res.friedman:
        m = _matrix(runs[runs["variant"] == f.stratum], "experiment")[["exp1", "exp2", "exp3"]]
        assert f.groups == ["exp1", "exp2", "exp3"]
        assert np.isclose(f.p, stats.friedmanchisquare(*m.to_numpy().T).pvalue, rtol=1e-9)


# --- Table 6 from the committed runs ---
# `motorde compare` on Exp 1 vs Exp 2 gives Table 6's signed-rank results from the same runs.
#
# Two independent references: scipy.stats.wilcoxon on the runs.csv values paired by seed (read here
# with plain pandas), and the committed report's table6_wilcoxon.csv, built by `motorde stats`.
def test_signed_rank_matches_scipy_and_the_report():
    frame, _ = compare.load_runs([RESULTS])
    res = compare.compare(compare.select(frame, "mean_abs_error", experiments=["exp1", "exp2"]), by="experiment", test="nonparametric",
                          n_boot=100)
    got = {p.stratum: p for p in res.pairwise}
    runs = {e: pd.read_csv(RESULTS / e / "runs.csv") for e in ("exp1", "exp2")}
    report = pd.read_csv(RESULTS / "report" / "tables" / "table6_wilcoxon.csv")
    assert len(report) == 9
    for _, rec in report.iterrows():
        variant = rec["comparison"].split(" vs ")[0]
        p = got[variant]
        assert (p.first, p.second, p.test, p.pairs) == ("exp1", "exp2", "signed-rank", 30)
        a = runs["exp1"][runs["exp1"]["variant"] == variant].set_index("seed")["mean_abs_error"].sort_index()
        b = runs["exp2"][runs["exp2"]["variant"] == variant].set_index("seed")["mean_abs_error"].sort_index()
        ref = stats.wilcoxon(b.to_numpy() - a.to_numpy(), alternative="two-sided")
        assert np.isclose(p.p, ref.pvalue, rtol=1e-12)
        assert (p.r_plus, p.r_minus) == (rec["R+"], rec["R-"])  # the report's
        assert np.isclose(p.p, rec["p"], rtol=1e-9)
        assert np.isclose(p.p_holm, rec["p Holm"], rtol=1e-9)  # Holm over the same nine tests
    # the oracle exists in Exp 1 only: a stratum with one group, reported as not compared
    assert any(s.startswith("oracle") for s in res.skipped)
