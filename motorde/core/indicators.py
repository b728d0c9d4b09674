"""Quality indicators of a two-objective approximation set: exact hypervolume and IGD.

Both take objective vectors only (minimisation) and are plain functions of the point sets,
so they can be checked against pymoo's ``HV`` and ``IGD`` on the same inputs.
"""
from __future__ import annotations

import numpy as np


def hypervolume_2d(F: np.ndarray, ref: np.ndarray) -> float:
    """Exact hypervolume of F (N, 2) with respect to the reference point ``ref`` (2,).

    The area of the union of boxes [f, ref] over the points f that are strictly better than
    ``ref`` in both objectives (others add nothing). Sweep: sort by f1, keep the staircase of
    non-dominated points (f2 strictly decreasing), sum the rectangles (ref1 - f1_i) *
    (f2_{i-1} - f2_i) with f2_0 = ref2. O(N log N). Non-finite rows are ignored.
    """
    F = np.asarray(F, float).reshape(-1, 2)
    ref = np.asarray(ref, float).reshape(2)
    F = F[np.isfinite(F).all(axis=1) & (F < ref).all(axis=1)]
    if F.shape[0] == 0:
        return 0.0
    F = F[np.lexsort((F[:, 1], F[:, 0]))]
    best_before = np.r_[np.inf, np.minimum.accumulate(F[:-1, 1])]
    S = F[F[:, 1] < best_before]          # staircase: f1 increasing, f2 strictly decreasing
    upper = np.r_[ref[1], S[:-1, 1]]
    return float(np.sum((ref[0] - S[:, 0]) * (upper - S[:, 1])))


def igd(F: np.ndarray, front: np.ndarray) -> float:
    """Inverted generational distance of F (N, M) to a reference front sample (K, M).

    IGD = (1/K) sum_k min_n ||front_k - F_n||_2 (mean Euclidean distance from each reference
    point to its nearest member of F; no normalisation, as pymoo's default). An empty or
    all-non-finite F gives inf.
    """
    F = np.asarray(F, float)
    front = np.asarray(front, float)
    F = F[np.isfinite(F).all(axis=1)] if F.size else F.reshape(0, front.shape[1])
    if F.shape[0] == 0:
        return float("inf")
    # chunk the reference front so the (K, N) distance matrix stays small
    out = np.empty(front.shape[0])
    step = max(1, 2_000_000 // max(F.shape[0], 1))
    for i in range(0, front.shape[0], step):
        d = front[i:i + step, None, :] - F[None, :, :]
        out[i:i + step] = np.sqrt((d * d).sum(axis=2)).min(axis=1)
    return float(out.mean())
