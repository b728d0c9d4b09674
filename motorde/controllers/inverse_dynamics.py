"""Inverse-dynamics velocity controller of the DC-motor paper, DC eq. 2.

Differentiating dx2/dt of DC eq. 1 once and imposing
``d2x2/dt2 = ddw_r + kp e + kd de`` (e = w_r - x2) gives

    u = [ddw_r + kp e + kd de + pb1 pb2 x3 - pb1^2 x2  -  pb1 pb6] / (pb2 pb5)
        + pb3 x2 / pb5 + pb4 x3 / pb5

The paper prints ``+ pb1 pb6`` (reading note 2); ``p1p6_sign`` selects either.
``de = dw_r - dx2/dt`` needs the acceleration dx2/dt, which is not measured; see
:func:`acceleration_estimate`.
"""
from __future__ import annotations

import numpy as np

from motorde.core.choices import choices

KP = 34524.0
KD = 368.0
W_REF = 52.35  # rad/s

P1P6_SIGNS = {"derived": -1.0, "printed": +1.0}
# controller.acceleration; a value's position is its code in the numba kernel (ACC_*)
ACCELERATION_ESTIMATES = choices("AccelerationEstimates", "model difference plant")


def acceleration_estimate(mode: str, x: np.ndarray, p_bar: np.ndarray, *, x2_prev: float,
                          dt: float, p_true: np.ndarray) -> np.ndarray:
    """dx2/dt used in ``de``; shape (N,) for ``p_bar`` (N, 6).

    model:      the controller's own estimated model, -pb1 x2 + pb2 x3 - pb6 (DC eq. 1 with p_bar);
    difference: backward difference of the measured speed, (x2 - x2_prev) / dt;
    plant:      the true plant's dx2/dt (an idealised sensor; not available in practice).
    """
    n = p_bar.shape[0]
    if mode == ACCELERATION_ESTIMATES.model:
        return -p_bar[:, 0] * x[1] + p_bar[:, 1] * x[2] - p_bar[:, 5]
    if mode == ACCELERATION_ESTIMATES.difference:
        return np.full(n, (x[1] - x2_prev) / dt)
    if mode == ACCELERATION_ESTIMATES.plant:
        return np.full(n, -p_true[0] * x[1] + p_true[1] * x[2] - p_true[5])
    raise ValueError(f"acceleration estimate {mode!r}: allowed {', '.join(ACCELERATION_ESTIMATES)}")


def control(x: np.ndarray, p_bar: np.ndarray, x2_dot: np.ndarray, *, kp: float = KP,
            kd: float = KD, w_ref: float = W_REF, p1p6_sign: float = -1.0) -> np.ndarray:
    """DC eq. 2 for every row of ``p_bar`` (N, 6) at the measured state ``x`` (3,).

    ``x2_dot`` (N,) is the acceleration estimate. The reference is constant, so
    dw_r = ddw_r = 0. A zero pb2*pb5 gives +-inf (or NaN), which the problem treats as
    infeasible rather than as an error.
    """
    pb1, pb2, pb3, pb4, pb5, pb6 = (p_bar[:, k] for k in range(6))
    e = w_ref - x[1]
    de = -x2_dot
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        num = kp * e + kd * de + pb1 * pb2 * x[2] - pb1 * pb1 * x[1] + p1p6_sign * pb1 * pb6
        return num / (pb2 * pb5) + pb3 * x[1] / pb5 + pb4 * x[2] / pb5
