"""The inline PCG64 stream also gives numpy's permutations and bounded-integer blocks.

NSGA-II's tournament draws ``Generator.permutation(n)`` (numpy's Fisher-Yates shuffle on masked
32-bit rejection, ``random_interval``) and PSO's leader choice ``Generator.integers(n, size=...)``
(Lemire on the buffered 32-bit halves); the compiled NSGA-II / PSO must consume the Generator's
stream number for number, interleaved with ``random()`` doubles, and leave its state where numpy
leaves it.
"""
import numpy as np
import pytest
from numba import njit

from motorde.kernels import dc_kernels as K


@njit(cache=False)
def _draws(st, ops, out, buf):
    """ops[i] < 0: permutation(-ops[i]); 0: random(); > 0: integers(ops[i], size=3)."""
    p = 0
    for o in ops:
        if o < 0:
            K.pcg_permutation(st, -o, buf)
            for i in range(-o):
                out[p] = buf[i]
                p += 1
        elif o == 0:
            out[p] = K.draw_double(st)
            p += 1
        else:
            for _ in range(3):
                out[p] = K.draw_index(st, o)
                p += 1
    return p


def _reference(g: np.random.Generator, ops: np.ndarray) -> list[float]:
    ref: list[float] = []
    for o in ops:
        if o < 0:
            ref.extend(g.permutation(-o).tolist())
        elif o == 0:
            ref.append(g.random())
        else:
            ref.extend(g.integers(o, size=3).tolist())
    return ref


@pytest.mark.parametrize("seed", [0, 20171029, 2**64 - 3])
def test_permutations_and_integer_blocks_follow_the_generator(seed):
    # sizes 1 and 2 (no draw / one draw), population sizes, a non-power-of-two near 2^k (many
    # rejections), a large one; doubles in between so the buffered 32-bit half is crossed
    ops = np.random.default_rng(seed % 1000).choice([0, 0, 0, -1, -2, -3, -25, -50, -65, -1000, 1, 2, 25, 33], 4000)
    g_ref, g = np.random.default_rng(seed), np.random.default_rng(seed)
    ref = _reference(g_ref, ops)
    st = K.pcg_state(g)
    out, buf = np.empty(len(ref) + 1), np.empty(1000, np.int64)
    n = _draws(st, ops, out, buf)
    assert n == len(ref)
    assert np.array_equal(out[:n], np.array(ref, float))
    K.set_pcg_state(g, st)
    assert g.bit_generator.state == g_ref.bit_generator.state


def test_a_permutation_is_one():
    st = K.pcg_state(np.random.default_rng(5))
    out = np.empty(200, np.int64)
    K.pcg_permutation(st, 200, out)
    assert sorted(out.tolist()) == list(range(200))
