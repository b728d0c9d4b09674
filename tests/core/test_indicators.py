"""Exact 2-D hypervolume and IGD against closed-form values."""
from __future__ import annotations

import numpy as np
import pytest

from motorde.core.indicators import hypervolume_2d, igd


def test_hypervolume_single_point_is_a_rectangle():
    assert hypervolume_2d(np.array([[0.2, 0.5]]), np.array([1.0, 1.0])) == pytest.approx(0.8 * 0.5)


def test_hypervolume_staircase_hand_computed():
    F = np.array([[0.0, 2.0], [1.0, 1.0], [2.0, 0.0]])
    # union of [0,3]x[2,3], [1,3]x[1,3], [2,3]x[0,3]: 3*1 + 2*1 + 1*1
    assert hypervolume_2d(F, np.array([3.0, 3.0])) == pytest.approx(6.0)


def test_hypervolume_ignores_dominated_duplicate_and_outside_points():
    F = np.array([[0.0, 2.0], [1.0, 1.0], [2.0, 0.0]])
    extra = np.array([[1.5, 1.5], [1.0, 1.0], [3.5, -1.0], [np.inf, 0.0], [3.0, 0.0]])
    assert hypervolume_2d(np.concatenate([F, extra]), np.array([3.0, 3.0])) == pytest.approx(6.0)
    assert hypervolume_2d(np.empty((0, 2)), np.array([1.0, 1.0])) == 0.0


def test_hypervolume_of_dense_linear_front_tends_to_triangle():
    # front f2 = 1 - f1 with ref (1, 1): area of the triangle above the line = 1/2
    f1 = np.linspace(0, 1, 100001)
    assert hypervolume_2d(np.column_stack([f1, 1 - f1]), np.array([1.0, 1.0])) == pytest.approx(0.5, abs=1e-4)


def test_igd_hand_computed():
    front = np.array([[0.0, 1.0], [1.0, 0.0]])
    F = np.array([[0.0, 0.0]])
    assert igd(F, front) == pytest.approx(1.0)
    F2 = np.array([[0.0, 1.0], [3.0, 4.0]])
    assert igd(F2, front) == pytest.approx((0.0 + np.sqrt(2.0)) / 2)


def test_igd_zero_on_the_front_and_inf_when_empty():
    front = np.random.default_rng(0).random((50, 2))
    assert igd(front, front) == 0.0
    assert igd(np.empty((0, 2)), front) == np.inf
