"""Compiled (numba) kernels: the DC-motor on-line tuning loop for algorithm "mde".

``fast_closed_loop`` is what ``dc_motor.closed_loop`` dispatches to when
``optimiser.engine`` is ``"numba"``; the kernels themselves live in :mod:`.dc_kernels`.
"""
from motorde.kernels.fast_loop import fast_closed_loop

__all__ = ["fast_closed_loop"]
