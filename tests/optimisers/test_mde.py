"""F dithering in mde.py: the default (None) leaves the fixed-F behaviour and the stream unchanged."""
import numpy as np

from motorde.core.problem import evaluate_population
from motorde.optimisers.mde import DESettings, mde_optimise


class Sphere2:
    n_var, n_obj = 2, 2
    lower, upper = np.zeros(2), np.ones(2)
    constraint_groups = np.zeros(1, dtype=int)
    constraint_scale = np.ones(1)

    def evaluate(self, X):
        from motorde.core.problem import Evaluation
        return Evaluation(np.stack([X[:, 0], 1 - X[:, 0] + X[:, 1] ** 2], 1), -np.ones((len(X), 1)))


def _run(s):
    rng = np.random.default_rng(1)
    pop = evaluate_population(Sphere2(), rng.random((8, 2)))
    return mde_optimise(Sphere2(), pop, None, rng, s)[0].X


def test_f_range_none_is_the_default():
    assert DESettings("rand/1/bin", 0.5, 0.0, 0.9, 8, 5).F_range is None


def test_degenerate_f_range_changes_the_random_stream():
    # F_range = (0.5, 0.5) draws F = 0.5 but consumes one number per generation: trajectories differ
    base = _run(DESettings("rand/1/bin", 0.5, 0.0, 0.9, 8, 5))
    dither = _run(DESettings("rand/1/bin", 0.5, 0.0, 0.9, 8, 5, F_range=(0.5, 0.5)))
    assert not np.array_equal(base, dither)
