"""The lockstep distinct indices (``distinct_indices_lanes``) are the reference's, bit for bit.

The kernel draws the (NP, NP) uniform block of ``de_variants.distinct_indices`` with every row
started from a jumped state instead of one draw after another; the indices and the state it
leaves must be exactly those of drawing the block in order, or every MDE run would change.
"""
import numpy as np
import pytest
from numba import njit

from motorde.kernels import dc_kernels as K
from motorde.optimisers import de_variants as dv

_U64 = (1 << 64) - 1
_M = (int(K._PCG_MUL_HI) << 64) | int(K._PCG_MUL_LO)


@njit(cache=False)
def _draw_distinct(st, n_pop, k, R):
    K.draw_distinct(st, n_pop, k, R, K.SAMPLER_ARGSORT)


def _generator(state: int, inc: int, has_uint32: int = 0, uinteger: int = 0) -> np.random.Generator:
    """A PCG64 Generator on an exact 128-bit state and (odd) increment."""
    g = np.random.Generator(np.random.PCG64(0))
    s = g.bit_generator.state
    s["state"] = {"state": state & ((1 << 128) - 1), "inc": inc & ((1 << 128) - 1)}
    s["has_uint32"], s["uinteger"] = has_uint32, uinteger
    g.bit_generator.state = s
    return g


def _states(n: int) -> list[np.random.Generator]:
    """Seeded Generators and crafted ones: the low half about to carry, all-ones states and
    increments, a buffered 32-bit half (which random() must leave alone)."""
    gens = [np.random.Generator(np.random.PCG64(s)) for s in range(n)]
    gens += [_generator(_U64, (1 << 128) - 1), _generator(_U64 - 3, _U64 | 1),
             _generator((1 << 128) - 1, 1), _generator(0, (1 << 127) | 1, 1, 0xDEADBEEF)]
    return gens


@pytest.mark.parametrize("d", [0, 1, 2, 3, 25, 625, 1024, 40000, 2**63 - 1])
def test_jump_is_d_steps(d):
    inc = int(np.random.Generator(np.random.PCG64(d)).bit_generator.state["state"]["inc"])
    ah, al, ch, cl = K.pcg_jump(np.uint64(inc >> 64), np.uint64(inc & _U64), d)
    A, C = (int(ah) << 64) | int(al), (int(ch) << 64) | int(cl)
    assert A == pow(_M, d, 1 << 128)
    if d <= 1024:
        assert C == inc * sum(pow(_M, e, 1 << 128) for e in range(d)) % (1 << 128)
    g = _generator(0x0123456789ABCDEF_FEDCBA9876543210, inc)  # numpy's own advance as the oracle
    s0 = g.bit_generator.state["state"]["state"]
    g.bit_generator.advance(d)
    assert g.bit_generator.state["state"]["state"] == (A * s0 + C) % (1 << 128)


@pytest.mark.parametrize("k", [2, 3, 4])
def test_lanes_equal_the_reference_loop_for_every_population_size(k):
    for NP in range(k + 1, 201):
        for g_ref in _states(2):
            g = np.random.Generator(np.random.PCG64(0))
            g.bit_generator.state = g_ref.bit_generator.state
            st, st_old = K.pcg_state(g), K.pcg_state(g)
            R_ref, R, R_old = (np.full((NP, 4), -1, np.int64) for _ in range(3))
            for _ in range(2):  # consecutive generations: the stream must be consumed alike
                K.distinct_indices(g_ref, NP, k, R_ref)
                K.distinct_indices_lanes(st, NP, k, R)
                K.distinct_indices_pcg(st_old, NP, k, R_old)
                assert np.array_equal(R[:, :k], R_ref[:, :k]), (NP, k)
                assert np.array_equal(R_old[:, :k], R_ref[:, :k]), (NP, k)
                assert np.array_equal(st, st_old)
            K.set_pcg_state(g, st)
            assert g.bit_generator.state == g_ref.bit_generator.state, (NP, k)


@pytest.mark.parametrize("NP,k", [(4, 3), (25, 3), (33, 4), (64, 2), (200, 4)])
def test_lanes_equal_numpy_argsort(NP, k):
    for g_ref in _states(8):
        g = np.random.Generator(np.random.PCG64(0))
        g.bit_generator.state = g_ref.bit_generator.state
        st = K.pcg_state(g)
        R = np.full((NP, 4), -1, np.int64)
        for _ in range(3):
            _draw_distinct(st, NP, k, R)
            assert np.array_equal(R[:, :k], dv.distinct_indices_argsort(NP, k, g_ref))
        K.set_pcg_state(g, st)
        assert g.bit_generator.state == g_ref.bit_generator.state
        assert g.random(3).tolist() == g_ref.random(3).tolist()


@pytest.mark.parametrize("NP", [2048, 2049])
def test_the_largest_population_and_the_fallback_beyond(NP):
    # keys carry the column in 11 bits, so up to 2048 the lanes run, beyond the reference loop
    g_ref, g = np.random.default_rng(NP), np.random.default_rng(NP)
    st = K.pcg_state(g)
    R, R_ref = np.zeros((NP, 4), np.int64), np.zeros((NP, 4), np.int64)
    _draw_distinct(st, NP, 4, R)
    K.distinct_indices(g_ref, NP, 4, R_ref)
    assert np.array_equal(R, R_ref)
    K.set_pcg_state(g, st)
    assert g.bit_generator.state == g_ref.bit_generator.state
