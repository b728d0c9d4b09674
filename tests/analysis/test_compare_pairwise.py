"""Pairwise tests of `motorde compare`: paired by seed when the seeds match, rank-sum (said so) when not."""
import numpy as np
import pandas as pd
from scipy import stats

from motorde.analysis import compare


def _runs(experiment, seeds, values):
    return pd.DataFrame({"experiment": experiment, "point": "", "algorithm": "mde", "variant": "rand/1/bin",
                         "seed": seeds, "mean_abs_error": values, "base_seed": np.nan})


def test_different_seeds_fall_back_to_rank_sum():
    rng = np.random.default_rng(3)
    a, b = rng.normal(1.0, 0.1, 10), rng.normal(1.2, 0.1, 8)
    frame = pd.concat([_runs("A", range(10), a), _runs("B", range(10, 18), b)], ignore_index=True)
    res = compare.compare(frame, by="experiment", n_boot=100)
    (p,) = res.pairwise
    assert p.test == "rank-sum" and p.pairs == 0
    assert "seeds differ" in p.why_unpaired and "only A: 0-9" in p.why_unpaired
    assert np.isclose(p.p, stats.mannwhitneyu(a, b, alternative="two-sided").pvalue)
    assert "UNPAIRED" in "\n".join(compare.terminal_lines(res))


def test_same_seeds_are_paired():
    rng = np.random.default_rng(4)
    a = rng.normal(1.0, 0.1, 12)
    frame = pd.concat([_runs("A", range(12), a), _runs("B", range(12), a + rng.normal(0.05, 0.05, 12))])
    (p,) = compare.compare(frame, by="experiment", n_boot=100).pairwise
    assert p.test == "signed-rank" and p.pairs == 12 and p.why_unpaired == ""


def test_lower_is_better_orientation_of_a12():
    frame = pd.concat([_runs("A", range(5), [1.0] * 5), _runs("B", range(5), [2.0] * 5)])
    (low,) = compare.compare(frame, by="experiment", n_boot=100).pairwise
    (high,) = compare.compare(frame, by="experiment", lower_is_better=False, n_boot=100).pairwise
    assert (low.a12, low.r_plus) == (1.0, 15.0)   # A always has the smaller value
    assert (high.a12, high.r_plus) == (0.0, 0.0)
