"""DC eq. 28: the numpy filter against its step response, and the kernel's twin against the numpy one."""
from __future__ import annotations

import numpy as np
import pytest

from motorde.controllers.parameter_filter import FILTER_KINDS, eq28_filter, filter_state
from motorde.kernels import dc as K


def run_filter_numpy(kind: str, raw: np.ndarray, alpha: float) -> np.ndarray:
    """Applied p_bar (n, 6) for raw choices (n, 6), the state starting at 0 (filter.init zero)."""
    applied, prev_applied, prev_raw = np.empty_like(raw), np.zeros(6), np.zeros(6)
    for k in range(raw.shape[0]):
        state = filter_state(kind, prev_applied, prev_raw)
        applied[k] = raw[k] if state is None else eq28_filter(raw[k], state, alpha)
        prev_applied, prev_raw = applied[k], raw[k]
    return applied


def run_filter_kernel(kind: str, raw: np.ndarray, alpha: float) -> np.ndarray:
    code = FILTER_KINDS.index(kind)
    applied, prev_applied, prev_raw, state = np.empty_like(raw), np.zeros(6), np.zeros(6), np.zeros(6)
    for k in range(raw.shape[0]):
        if code == K.FILT_NONE:
            applied[k] = raw[k]
        else:
            K.filter_state(code, prev_applied, prev_raw, state)
            for j in range(6):
                applied[k, j] = K.eq28_filter(alpha, raw[k, j], state[j])
        prev_applied, prev_raw = applied[k], raw[k]
    return applied


def test_step_response():
    # a unit step from 0: the low-pass (ema) reaches 1 - (1 - alpha)^(k+1); the two-tap reading
    # as printed is alpha at the step and 1 from the next sample on
    alpha, n = 0.3, 12
    step = np.ones((n, 6))
    k = np.arange(n)[:, None]
    np.testing.assert_allclose(run_filter_numpy("ema", step, alpha),
                               np.broadcast_to(1.0 - (1.0 - alpha) ** (k + 1), step.shape),
                               rtol=1e-14)
    two_tap = np.ones((n, 6))
    two_tap[0] = alpha
    np.testing.assert_allclose(run_filter_numpy("two_tap", step, alpha), two_tap, rtol=1e-15)
    assert np.array_equal(run_filter_numpy("none", step, alpha), step)


@pytest.mark.parametrize("kind", FILTER_KINDS)
@pytest.mark.parametrize("alpha", [0.5, 0.3, 1.0])
def test_kernel_twin_bit_for_bit(kind, alpha):
    step = np.ones((12, 6)) * [1.0, 600.0, 2.5, 50.0, 5.0, -100.0]
    noisy = np.random.default_rng(28).normal(0.0, 100.0, (50, 6))
    for raw in (step, noisy):
        assert np.array_equal(run_filter_kernel(kind, raw, alpha), run_filter_numpy(kind, raw, alpha))


def test_filters_candidates_row_by_row():
    # the window problem filters a population (N, 6) against one state (6,)
    r = np.random.default_rng(29)
    P, state = r.normal(size=(7, 6)), r.normal(size=6)
    out = eq28_filter(P, state, 0.4)
    for i in range(7):
        assert np.array_equal(out[i], eq28_filter(P[i], state, 0.4))
