"""motorde.analysis.statistics against scipy.stats, derivations and the paper's own Tables 6-8."""
from __future__ import annotations

import itertools
from decimal import Decimal

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import stats

from motorde.analysis import claims, published
from motorde.analysis import statistics as S


def data_with_r_plus(r_plus: int, n: int) -> np.ndarray:
    """Differences with |d| ranks 1..n (no ties) whose positive ranks sum to r_plus (greedy subset)."""
    positive, left = set(), r_plus
    for r in range(n, 0, -1):
        if r <= left:
            positive.add(r)
            left -= r
    assert left == 0
    return np.array([r if r in positive else -r for r in range(1, n + 1)], float)


# --- exact null distribution --------------------------------------------------------------------

def test_signed_rank_counts_match_enumeration():
    n = 8
    brute = np.zeros(n * (n + 1) // 2 + 1, int)
    for signs in itertools.product((0, 1), repeat=n):
        brute[sum(r for r, s in zip(range(1, n + 1), signs) if s)] += 1
    assert list(S.signed_rank_counts(n)) == brute.tolist()


@pytest.mark.parametrize("n,r_plus", [(10, 0), (10, 12), (10, 40), (20, 60), (30, 304), (30, 440), (45, 700)])
def test_exact_p_from_r_plus_matches_scipy(n, r_plus):
    d = data_with_r_plus(r_plus, n)
    ref = stats.wilcoxon(d, alternative="two-sided", method="exact").pvalue
    assert S.exact_signed_rank_p(r_plus, n) == pytest.approx(ref, rel=1e-12)


def test_exact_p_all_one_sign_is_two_over_two_to_the_n():
    assert S.exact_signed_rank_p(465, 30) == pytest.approx(2 / 2 ** 30, rel=1e-15)


# --- the paired test ----------------------------------------------------------------------------

@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.01, 10.0), min_size=5, max_size=40, unique=True),
       st.integers(0, 2 ** 31 - 1))
def test_r_plus_is_scipy_one_sided_statistic(values, seed):
    rng = np.random.default_rng(seed)
    first = np.asarray(values)
    second = first + rng.permutation(np.linspace(-1.0, 1.3, first.size)) + 1e-3
    res = S.wilcoxon_signed_rank(first, second)
    ref = stats.wilcoxon(second - first, alternative="greater")
    assert res.r_plus == pytest.approx(ref.statistic)


def test_two_sided_exact_p_matches_scipy_without_ties():
    rng = np.random.default_rng(1)
    a, b = rng.normal(1.0, 0.2, 25), rng.normal(1.1, 0.2, 25)
    res = S.wilcoxon_signed_rank(a, b)
    ref = stats.wilcoxon(b - a, method="exact")
    assert (res.method, res.p) == ("exact", pytest.approx(ref.pvalue, rel=1e-12))


@pytest.mark.parametrize("n", [49, 50])
def test_the_exact_test_reaches_n_50(n):
    """The exact distribution up to n = 50 pairs (scipy's own limit; a cut below 50 used to pass):
    p is the count of sign assignments, which the normal approximation misses at this R+."""
    d = data_with_r_plus(n * (n + 1) // 4 - 3 * n, n)  # a clear but finite effect, no ties, no zeros
    res = S.wilcoxon_signed_rank(np.zeros(n), d)
    exact = S.exact_signed_rank_p(res.r_plus, n)
    approx = stats.wilcoxon(d, method="approx").pvalue
    assert res.method == "exact" and res.p == pytest.approx(exact, rel=1e-12)
    assert abs(approx - exact) > 1e-6 * exact  # the approximation is measurably another number


def test_above_50_pairs_the_normal_approximation():
    d = data_with_r_plus(51 * 52 // 4 - 153, 51)
    res = S.wilcoxon_signed_rank(np.zeros(51), d)
    assert res.method == "approx" and res.p == pytest.approx(stats.wilcoxon(d, method="approx").pvalue, rel=1e-12)


def test_ties_switch_to_normal_approximation_like_scipy():
    a = np.zeros(12)
    b = np.array([1, 1, 2, 2, 3, 3, -1, 4, 5, 6, 7, -2], float)
    res = S.wilcoxon_signed_rank(a, b)
    ref = stats.wilcoxon(b, method="approx")
    assert (res.method, res.p) == ("approx", pytest.approx(ref.pvalue, rel=1e-12))


def test_zero_differences_are_dropped_and_counted():
    a = np.array([1.0, 2.0, 3.0, 4.0, 5.0, 6.0])
    b = np.array([1.0, 2.5, 3.0, 4.7, 5.1, 6.9])
    res = S.wilcoxon_signed_rank(a, b)
    assert (res.n_zero, res.n_used) == (2, 4)


def test_nan_pairs_are_dropped():
    a = np.array([1.0, 2.0, np.nan, 4.0, 5.0, 6.0])
    b = np.array([1.5, np.nan, 3.0, 4.7, 5.1, 6.9])
    assert S.wilcoxon_signed_rank(a, b).n_pairs == 4


def test_diverged_run_ranks_as_largest_difference():
    a = np.array([1.0, 2.0, 3.0, 4.0, 5.0])
    b = np.array([1.1, 2.3, 2.9, 4.4, np.inf])   # the second algorithm diverged in the last run
    res = S.wilcoxon_signed_rank(a, b)
    # d = 0.1, 0.3, -0.1, 0.4, inf -> |d| ranks 1.5, 3, 1.5, 4, 5 (the two 0.1 tie; inf is largest)
    assert (res.r_plus, res.r_minus) == (1.5 + 3 + 4 + 5, 1.5)


def test_both_diverged_is_a_zero_difference():
    a = np.array([1.0, np.inf, 3.0, 4.0])
    b = np.array([1.5, np.inf, 3.6, 4.7])
    assert S.wilcoxon_signed_rank(a, b).n_zero == 1


def test_min_attainable_p_for_three_pairs():
    assert S.min_attainable_p(3) == 0.25


# --- Holm ---------------------------------------------------------------------------------------

def test_holm_hand_worked_example():
    # sorted 0.005, 0.01, 0.03, 0.04 -> x4, x3, x2, x1 = 0.02, 0.03, 0.06, 0.04 -> monotone 0.06
    out = S.holm([0.01, 0.04, 0.03, 0.005])
    np.testing.assert_allclose(out, [0.03, 0.06, 0.06, 0.02])


def test_holm_ignores_nan_entries():
    out = S.holm([0.01, np.nan, 0.02])
    np.testing.assert_allclose(out, [0.02, np.nan, 0.02])


# --- independent samples ------------------------------------------------------------------------

def test_rank_sum_matches_scipy_mannwhitneyu():
    rng = np.random.default_rng(2)
    a, b = rng.normal(0, 1, 17), rng.normal(0.5, 1, 23)
    assert S.rank_sum_p(a, b) == pytest.approx(stats.mannwhitneyu(a, b, alternative="two-sided").pvalue)


def test_a12_is_u_over_mn():
    rng = np.random.default_rng(3)
    a, b = np.round(rng.normal(0, 1, 15), 1), np.round(rng.normal(0.3, 1, 11), 1)  # with ties
    u = stats.mannwhitneyu(a, b).statistic
    assert S.a12(a, b) == pytest.approx(u / (a.size * b.size))


def test_bootstrap_requires_an_explicit_generator():
    with pytest.raises(TypeError):
        S.a12_bootstrap_ci([1, 2, 3], [2, 3, 4], rng=42)


def test_bootstrap_is_reproducible_with_the_same_seed():
    x, y = np.arange(10.0), np.arange(10.0) + 2.5
    c1 = S.a12_bootstrap_ci(x, y, np.random.default_rng(7), n_boot=500)
    c2 = S.a12_bootstrap_ci(x, y, np.random.default_rng(7), n_boot=500)
    assert c1 == c2


def test_bootstrap_ci_of_complete_separation_is_one():
    assert S.a12_bootstrap_ci(np.arange(10.0) + 100, np.arange(10.0), np.random.default_rng(0),
                              n_boot=300) == (1.0, 1.0)


def test_bootstrap_ci_covers_the_true_a12():
    # X ~ N(d, 1), Y ~ N(0, 1): A12 = P(X > Y) = Phi(d / sqrt 2)
    rng = np.random.default_rng(11)
    d = 0.5
    x, y = rng.normal(d, 1, 150), rng.normal(0, 1, 150)
    lo, hi = S.a12_bootstrap_ci(x, y, np.random.default_rng(12), n_boot=1000)
    assert lo < stats.norm.cdf(d / np.sqrt(2)) < hi


# --- pooled std and summaries -------------------------------------------------------------------

@settings(max_examples=50, deadline=None)
@given(st.lists(st.lists(st.floats(0, 100), min_size=1, max_size=30), min_size=1, max_size=8))
def test_pooled_std_equals_std_of_concatenated_samples(runs):
    arrs = [np.asarray(r) for r in runs]
    got = S.pooled_std([a.mean() for a in arrs], [a.std() for a in arrs], [a.size for a in arrs])
    assert got == pytest.approx(np.concatenate(arrs).std(), rel=1e-9, abs=1e-9)


def test_summary_excludes_and_counts_diverged_runs():
    s = S.summarise([0.2, 0.4, np.inf], [0.1, 0.1, np.inf], [10, 10, 10])
    assert (s.n_diverged, s.mean, s.best, s.worst) == (1, pytest.approx(0.3), 0.2, np.inf)


# --- printed precision --------------------------------------------------------------------------

@pytest.mark.parametrize("value,printed,kind", [(1.8626e-9, "1.8E-9", "truncated"), (0.080327, "0.0803", "rounded"),
                                                (1.6838e-6, "1.69E-6", "last-digit"), (0.5, "0.1", "mismatch")])
def test_compare_printed(value, printed, kind):
    assert S.compare_printed(value, printed) == kind


# --- acceptance: the paper's Tables 6-8 recomputed from n = 30 and R+ ---------------------------

PAPER_ROWS = [(t, i, r) for t in published.WILCOXON_TABLES for i, r in enumerate(published.wilcoxon_table(t)["rows"])]
# Rows whose printed p is not the exact p from R+ rounded or truncated; each is explained by a test below.
EXPLAINED = {("table8", "current-to-best/1/bin", "pso")}


@pytest.mark.parametrize("table,i,row", PAPER_ROWS, ids=[f"{t}-{i}" for t, i, _ in PAPER_ROWS])
def test_paper_p_recomputed_from_r_plus(table, i, row):
    key = (table, row["variant"], row["against"]["algorithm"])
    if key in EXPLAINED:
        pytest.skip("explained in test_table8_current_to_best_bin_vs_pso_is_a_last_digit_slip")
    p = S.exact_signed_rank_p(row["r_plus"], 30)
    assert S.compare_printed(p, row["p"]) in ("rounded", "truncated"), (p, row["p"])


@pytest.mark.parametrize("table,i,row", PAPER_ROWS, ids=[f"{t}-{i}" for t, i, _ in PAPER_ROWS])
def test_paper_p_via_scipy_on_data_with_that_r_plus(table, i, row):
    p = stats.wilcoxon(data_with_r_plus(row["r_plus"], 30), method="exact").pvalue
    q = S.printed_quantum(row["p"])
    assert abs(Decimal(repr(float(p))) - Decimal(row["p"])) <= q


def test_table7_last_row_r_minus_is_the_misprint():
    row = published.wilcoxon_table("table7")["rows"][-1]
    assert row["r_plus"] + row["r_minus"] == 460          # not 465 = 30 * 31 / 2
    from_r_plus = S.exact_signed_rank_p(row["r_plus"], 30)   # R- would be 7
    from_r_minus = S.exact_signed_rank_p(row["r_minus"], 30)  # R+ would be 463
    assert (S.compare_printed(from_r_plus, row["p"]) != "mismatch",
            S.compare_printed(from_r_minus, row["p"])) == (True, "mismatch")


def test_table8_current_to_best_bin_vs_pso_is_a_last_digit_slip():
    row = next(r for r in published.wilcoxon_table("table8")["rows"]
               if r["variant"] == "current-to-best/1/bin" and r["against"]["algorithm"] == "pso")
    p = S.exact_signed_rank_p(row["r_plus"], 30)   # 1.6838e-6: rounds and truncates to 1.68E-6
    assert (f"{p:.2E}", S.compare_printed(p, row["p"])) == ("1.68E-06", "last-digit")


# --- published data and claim rules -------------------------------------------------------------

def test_every_published_row_with_best_above_worst_is_flagged():
    for t in published.PERFORMANCE_TABLES:
        for r in published.performance_table(t)["rows"]:
            if r["best"] > r["worst"]:
                assert "best_above_worst" in r.get("flags", []), (t, r["variant"])


def test_table4_has_nine_rows_with_the_missing_name_flagged():
    rows = published.performance_table("table4")["rows"]
    assert [r["variant"] for r in rows if "name_missing" in r.get("flags", [])] == ["current-to-best/1"]


def test_table4_garbled_std_is_kept_as_printed_and_flagged():
    r = published.performance_row("table4", "rand/2/dir")
    assert (r["std"], r["flags"]) == (120500, ["std_garbled"])


@pytest.mark.parametrize("claim", ["C1", "C2", "C3", "C4", "C5"])
def test_claim_rules_hold_on_the_papers_own_values(claim):
    assert claims._paper_rule(claim) == claims.REPRODUCED


@pytest.mark.parametrize("parts,expected", [([True, True], "reproduced"), ([True, None], "partly reproduced"),
                                            ([True, False], "partly reproduced"), ([False, None], "not reproduced"),
                                            ([None, None], "not tested: no part could be tested"),
                                            ([True, "reversed"], "reversed")])
def test_verdict_rule(parts, expected):
    assert claims.verdict(parts) == expected


# --- one-sample test, Cliff's delta, Hodges-Lehmann intervals, the test choice ------------------

def test_one_sample_signed_rank_is_scipy_on_the_differences():
    rng = np.random.default_rng(3)
    x = rng.normal(1.0, 0.3, size=30)
    t = S.one_sample_signed_rank(x, 1.2)
    ref = stats.wilcoxon(1.2 - x, method="exact")
    assert t.p == pytest.approx(ref.pvalue, rel=1e-12) and t.method == "exact"
    assert t.r_plus == pytest.approx(stats.rankdata(np.abs(1.2 - x))[(1.2 - x) > 0].sum())
    # 30 runs all below a deterministic baseline: the smallest p there is, 2 / 2**30
    allbetter = S.one_sample_signed_rank(np.linspace(0.1, 0.5, 30), 0.869)
    assert allbetter.p == pytest.approx(2 / 2 ** 30) and allbetter.r_minus == 0


def test_cliffs_delta_is_two_a12_minus_one_and_counts_pairs():
    rng = np.random.default_rng(4)
    x, y = rng.integers(0, 5, 17).astype(float), rng.integers(0, 5, 11).astype(float)  # ties on purpose
    gt = sum(a > b for a in x for b in y)
    lt = sum(a < b for a in x for b in y)
    assert S.cliffs_delta(x, y) == pytest.approx((gt - lt) / (17 * 11))
    assert S.cliffs_delta(x, y) == pytest.approx(2 * S.a12(x, y) - 1)
    assert S.cliffs_magnitude(0.1) == "negligible" and S.cliffs_magnitude(-0.5) == "large"


def test_rank_sum_counts_match_enumeration():
    for m, n in ((1, 1), (2, 3), (3, 4), (4, 4)):
        counts = [0] * (m * n + 1)
        for first in itertools.combinations(range(m + n), m):
            counts[sum(sum(1 for j in set(range(m + n)) - set(first) if j < i) for i in first)] += 1
        assert S.rank_sum_counts(m, n) == tuple(counts)


@pytest.mark.parametrize("n", [8, 12, 30])
def test_paired_shift_interval_inverts_scipy_signed_rank(n):
    """Just inside the interval the exact two-sided signed-rank test (scipy) accepts the shift at
    1 - level; just outside it rejects: the interval is the set of shifts the test accepts."""
    rng = np.random.default_rng(n)
    a = rng.gamma(2.0, 1.0, n)
    b = a + rng.normal(0.4, 1.0, n)
    sh = S.median_shift_paired(a, b)
    d = b - a
    i, j = np.triu_indices(n)
    assert sh.estimate == pytest.approx(np.median((d[i] + d[j]) / 2))
    alpha = 1 - sh.level
    eps = 1e-9
    for s, inside in ((sh.low + eps, True), (sh.high - eps, True), (sh.low - eps, False), (sh.high + eps, False)):
        p = stats.wilcoxon(d - s, method="exact").pvalue
        assert (p > 0.05) == inside and (inside or p == pytest.approx(alpha))
    assert 0.95 <= sh.level < 0.99


def test_independent_shift_interval_inverts_scipy_mann_whitney():
    rng = np.random.default_rng(11)
    a, b = rng.normal(0, 1, 9), rng.normal(1, 1, 7)
    sh = S.median_shift_independent(a, b)
    assert sh.estimate == pytest.approx(np.median(b[None, :] - a[:, None]))
    eps = 1e-9
    for s, inside in ((sh.low + eps, True), (sh.high - eps, True), (sh.low - eps, False), (sh.high + eps, False)):
        p = stats.mannwhitneyu(b - s, a, method="exact").pvalue
        assert (p > 0.05) == inside


def test_shift_interval_unbounded_when_the_level_cannot_be_reached():
    sh = S.median_shift_paired([1.0, 2.0, 3.0], [2.0, 3.5, 3.2])  # 3 pairs: the exact p is never below 0.25
    assert sh.low == -np.inf and sh.high == np.inf and np.isfinite(sh.estimate)


def test_choose_test_follows_normality_and_variances():
    rng = np.random.default_rng(5)
    normal = {g: rng.normal(m, 1.0, 40) for g, m in (("a", 0), ("b", 1), ("c", 2))}
    ch = S.choose_test(normal)
    assert ch.parametric and ch.homoscedasticity == "Bartlett"
    assert ch.normality_alpha == pytest.approx(0.05 / 3)
    for g, v in normal.items():
        assert ch.normality[g] == pytest.approx(stats.shapiro(v).pvalue)
    skewed = {**normal, "c": rng.lognormal(0, 1.5, 40)}
    ch = S.choose_test(skewed)
    assert not ch.parametric and "Shapiro-Wilk rejects" in ch.reason and ch.homoscedasticity == "Levene"
    assert ch.homoscedasticity_p == pytest.approx(stats.levene(*skewed.values()).pvalue)
    unequal = {"a": rng.normal(0, 1, 40), "b": rng.normal(0, 1, 40), "c": rng.normal(0, 6, 40)}
    assert not S.choose_test(unequal).parametric
    assert not S.choose_test({g: v[:3] for g, v in normal.items()}).parametric  # too few runs to check


def test_rm_anova_matches_statsmodels_and_paired_t_matches_scipy():
    from statsmodels.stats.anova import AnovaRM
    import pandas as pd

    rng = np.random.default_rng(8)
    y = rng.normal(0, 1, (10, 4)) + np.arange(4) * 0.3 + rng.normal(0, 1, (10, 1))
    F, p, df1, df2 = S.rm_anova(y)
    long = pd.DataFrame([{"block": i, "g": j, "y": y[i, j]} for i in range(10) for j in range(4)])
    ref = AnovaRM(long, "y", "block", within=["g"]).fit().anova_table
    assert F == pytest.approx(ref["F Value"].iloc[0], rel=1e-10)
    assert p == pytest.approx(ref["Pr > F"].iloc[0], rel=1e-8) and (df1, df2) == (3, 27)
    t, pt = S.paired_t(y[:, 0], y[:, 1])
    ref = stats.ttest_rel(y[:, 1], y[:, 0])
    assert (t, pt) == (pytest.approx(ref.statistic), pytest.approx(ref.pvalue))
