"""Feasibility of Table II's four start points under the calibrated model (r_c = 0.2005 m),
each constraint value worked out by hand from CVT eq. (23)."""
from __future__ import annotations

import numpy as np
import pytest

from motorde.problems.cvt import constraints

R_C = 0.2005
# (start, the g_k that must be violated, one hand value among them: (k, g_k))
CASES = [
    ([13.4459, 0.0019, 0.02, 0.0826, 5.0, 0.01], {5}, (5, 0.0826 - 2.5 * 13.4459 * 0.0019)),  # p2: e_max > 2.5 mN
    ([38, 0.0017, 0.02, 0.0636, 10.0, 1.0], {4, 8}, (4, 38 * 0.0017 - 0.0636)),             # p1: mN > e_max
    ([28.8432, 0.0017, 0.02, 0.0550, 5.024, 0.017], set(),
     (8, 0.020 - (R_C - np.sqrt(2) * (0.0550 + 28.8432 * 0.0017)))),                         # margin 0.033 m
    ([30.77, 0.0017, 0.02, 0.0694, 5.121, 0.010], set(),
     (8, 0.020 - (R_C - np.sqrt(2) * (0.0694 + 30.77 * 0.0017)))),                           # margin 0.008 m
]


@pytest.mark.parametrize("start, violated, hand", CASES)
def test_table_ii_start_feasibility(start, violated, hand):
    g = constraints(np.array(start, float)[None, :], R_C)[0]
    assert {k + 1 for k in np.flatnonzero(g > 0)} == violated
    k, value = hand
    assert g[k - 1] == pytest.approx(value, rel=1e-12)
