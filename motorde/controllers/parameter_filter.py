"""The parameter filter of DC eq. 28, between the decision maker's choice and the controller.

DC eq. 28 is printed p_bar(t+dt) = alpha p_bar(t) + (1 - alpha) p_bar(t-dt) (reading note 8).
With p_bar*_k the raw choice of window k and p_bar_k the parameters applied by the controller
(DC eq. 2), the readings ``filter.kind`` selects are

    ema:     p_bar_k = alpha p_bar*_k + (1 - alpha) p_bar_(k-1)    (low-pass of the choices)
    two_tap: p_bar_k = alpha p_bar*_k + (1 - alpha) p_bar*_(k-1)   (the equation as printed)
    none:    p_bar_k = p_bar*_k

``filter.init``: ``first`` starts the filter at the first window's choice (it passes through
unfiltered), ``zero`` blends the first choice with p_bar = 0 of Algorithm 1 line 1.

Both numpy paths use :func:`eq28_filter`: the closed loop for the applied parameters
(``families.dc_motor.loop``) and the window problem for the control a candidate would produce
(``problems.dc_window``, g1/g2). The compiled twin is ``kernels.dc_kernels.eq28_filter``.
"""
from __future__ import annotations

import numpy as np

from motorde.core.choices import choices

FILTER_KINDS = choices("FilterKinds", "ema two_tap none")
FILTER_INITS = choices("FilterInits", "first zero")


def eq28_filter(raw: np.ndarray, previous: np.ndarray, alpha: float) -> np.ndarray:
    """DC eq. 28: alpha * raw + (1 - alpha) * previous.

    raw: (6,) a choice p_bar*, or (N, 6) candidates; previous: (6,) the filter state from
    :func:`filter_state`; alpha: the smoothing factor (``filter.alpha``). Same shape as ``raw``.
    """
    return alpha * raw + (1.0 - alpha) * previous


def filter_state(kind: str, prev_applied: np.ndarray, prev_raw: np.ndarray) -> np.ndarray | None:
    """What DC eq. 28 blends the new choice with: the previous applied p_bar (``ema``), the
    previous raw choice (``two_tap``), or None (``none``: no filter). All (6,)."""
    if kind == FILTER_KINDS.ema:
        return prev_applied
    if kind == FILTER_KINDS.two_tap:
        return prev_raw
    if kind == FILTER_KINDS.none:
        return None
    raise ValueError(f"filter kind {kind!r}: allowed {', '.join(FILTER_KINDS)}")
