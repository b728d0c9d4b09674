"""The inline PCG64 stream of ``dc_kernels`` is numpy's Generator, number for number.

The SIMD engine draws through ``draw_double`` / ``draw_index`` on a (6,) state array instead of
calling the Generator; every random number of a run must be the one the Generator gives, and
the state written back must continue the Generator's stream.
"""
import numpy as np
import pytest
from numba import njit

from motorde.kernels import dc_kernels as K


@njit(cache=False)
def _draws(g, ops, out):
    """ops[i] == 0: random(); otherwise integers(0, ops[i])."""
    for i in range(ops.shape[0]):
        if ops[i] == 0:
            out[i] = K.draw_double(g)
        else:
            out[i] = K.draw_index(g, ops[i])


@pytest.mark.parametrize("seed", [0, 2017, 2**63 + 5])
def test_inline_stream_equals_generator(seed):
    # random() and integers(0, n) interleaved, so the buffered 32-bit half (has_uint32) is used
    # both ways; n = 1 draws nothing in numpy; n = 3, 7 leave Lemire rejections possible
    ops = np.random.default_rng(1).choice([0, 0, 0, 1, 2, 3, 6, 7, 1 << 20, (1 << 32) - 5], 20000)
    g_ref, g = np.random.Generator(np.random.PCG64(seed)), np.random.Generator(np.random.PCG64(seed))
    ref = np.array([g_ref.random() if o == 0 else g_ref.integers(0, o) for o in ops], float)
    st = K.pcg_state(g)
    out = np.empty(ops.size)
    _draws(st, ops, out)
    assert np.array_equal(out, ref)
    K.set_pcg_state(g, st)
    assert g.bit_generator.state == g_ref.bit_generator.state
    assert g.random(5).tolist() == g_ref.random(5).tolist()


def test_generator_path_of_the_same_helpers_is_the_generator():
    ops = np.array([0, 6, 0, 0, 2, 6, 0])
    a, b = np.random.Generator(np.random.PCG64(9)), np.random.Generator(np.random.PCG64(9))
    out = np.empty(ops.size)
    _draws(a, ops, out)
    assert out.tolist() == [b.random() if o == 0 else float(b.integers(0, o)) for o in ops]


def test_state_of_another_bit_generator_is_refused():
    with pytest.raises(ValueError, match="PCG64"):
        K.pcg_state(np.random.Generator(np.random.MT19937(0)))
