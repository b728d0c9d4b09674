"""``optimisers.pareto``: the non-dominated mask and the non-dominated sort on hand-made fronts."""
import numpy as np

from motorde.optimisers.pareto import nondominated_mask, nondominated_sort


def test_nondominated_mask_simple_front():
    J = np.array([[0, 3], [1, 1], [3, 0], [2, 2], [1, 1]])
    assert nondominated_mask(J).tolist() == [True, True, True, False, True]


def test_nondominated_sort_ranks():
    J = np.array([[0, 3], [1, 1], [3, 0], [2, 2], [3, 3]])
    assert nondominated_sort(J).tolist() == [0, 0, 0, 1, 2]
