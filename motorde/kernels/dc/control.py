"""The plant and the controller of the DC-motor loop: one Euler step of DC eq. 1 (``plant_step``),
the inverse-dynamics control of DC eq. 2 (``control_u``) and the parameter filter of DC eq. 28
(``eq28_filter``, ``filter_state``), expression for expression as their numpy references.
"""
from __future__ import annotations

from numba import njit

from motorde.kernels.dc.codes import ACC_DIFFERENCE, ACC_MODEL, FILT_EMA, JIT


# --- controller: DC eq. 2 and the DC eq. 28 filter -------------------------------------------

@njit(**JIT)
def eq28_filter(alpha: float, raw: float, previous: float) -> float:
    """DC eq. 28 for one component: alpha raw + (1 - alpha) previous (``parameter_filter.eq28_filter``)."""
    return alpha * raw + (1.0 - alpha) * previous


@njit(**JIT)
def filter_state(kind, prev_applied, prev_raw, state):
    """state (6,) <- what DC eq. 28 blends with (``parameter_filter.filter_state``): the previous
    applied p_bar (FILT_EMA) or raw choice (FILT_TWO_TAP). Not called for FILT_NONE."""
    if kind == FILT_EMA:
        state[:] = prev_applied
    else:
        state[:] = prev_raw


@njit(**JIT)
def control_u(q1, q2, q3, q4, q5, q6, xs1, xs2, x2p, pt, acc_mode, dt, kp, kd, w_ref, sign):
    """DC eq. 2 for one (filtered) p_bar = (q1..q6) at a measured state with speed xs1 and current
    xs2; x2p: the speed one sample earlier, pt (6,): true p (acceleration "plant")."""
    if acc_mode == ACC_MODEL:
        acc = -q1 * xs1 + q2 * xs2 - q6
    else:
        acc = window_acceleration(acc_mode, xs1, xs2, x2p, pt, dt)
    return control_with(q1, q2, q3, q4, q5, q6, xs1, xs2, acc, kp, kd, w_ref, sign)


@njit(inline="always", **JIT)
def window_acceleration(acc_mode, xs1, xs2, x2p, pt, dt):
    """The acceleration of :func:`control_u` that does not depend on the candidate
    (ACC_DIFFERENCE, ACC_PLANT): one value per sample for all candidates."""
    if acc_mode == ACC_DIFFERENCE:
        return (xs1 - x2p) / dt
    return -pt[0] * xs1 + pt[1] * xs2 - pt[5]


@njit(inline="always", **JIT)
def control_with(q1, q2, q3, q4, q5, q6, xs1, xs2, acc, kp, kd, w_ref, sign):
    """DC eq. 2 given the acceleration estimate acc (the body of :func:`control_u`)."""
    e = w_ref - xs1
    num = kp * e + kd * (-acc) + q1 * q2 * xs2 - q1 * q1 * xs1 + sign * q1 * q6
    return num / (q2 * q5) + q3 * xs1 / q5 + q4 * xs2 / q5


@njit(**JIT)
def plant_step(x, k, u_plant, pk, dt):
    """x[k+1] (3,) from x[k] under u_plant and the true p pk (6,): one explicit Euler step of
    DC eq. 1 (``plants.dc_motor.euler_step``, Algorithm 1 line 3)."""
    xk = x[k]
    dx1 = -pk[0] * xk[1] + pk[1] * xk[2] - pk[5]
    dx2 = -pk[2] * xk[1] - pk[3] * xk[2] + pk[4] * u_plant
    x[k + 1, 0] = xk[0] + xk[1] * dt
    x[k + 1, 1] = xk[1] + dx1 * dt
    x[k + 1, 2] = xk[2] + dx2 * dt
