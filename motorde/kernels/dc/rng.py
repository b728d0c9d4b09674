"""The run's random stream drawn inline: numpy's PCG64 and its Generator methods, number for number.

numpy's PCG64 is a 128-bit LCG with the XSL-RR output; ``Generator.random`` is (next64 >> 11) 2^-53
and ``Generator.integers(0, n)`` for n <= 2^32 is Lemire's method on the buffered 32-bit halves.
Written out here, a draw is a few integer instructions instead of a call into the bit generator.
The state is a (6,) uint64 array [state_hi, state_lo, inc_hi, inc_lo, has_uint32, uinteger], read
from and written back to the run's Generator around a kernel (``pcg_state`` / ``set_pcg_state``;
tests/kernels/test_pcg_stream.py). ``pcg_jump`` is numpy's advance without applying it, for the
rows of a uniform block drawn in lockstep (``de.distinct_indices_lanes``).
"""
from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic, overload

from motorde.kernels.dc.codes import JIT


@intrinsic
def _mulhi64(typingctx, a, b):
    """High 64 bits of the 128-bit product of two uint64 (one mul instruction)."""
    sig = types.uint64(types.uint64, types.uint64)

    def codegen(context, builder, signature, args):
        i128 = ir.IntType(128)
        p = builder.mul(builder.zext(args[0], i128), builder.zext(args[1], i128))
        return builder.trunc(builder.lshr(p, ir.Constant(i128, 64)), ir.IntType(64))

    return sig, codegen


PCG_MUL_HI = np.uint64(2549297995355413924)   # numpy's PCG_DEFAULT_MULTIPLIER_128
PCG_MUL_LO = np.uint64(4865540595714422341)


@njit(**JIT)
def mul128(ah, al, bh, bl):
    """(hi, lo) of the 128-bit product (ah:al) (bh:bl) mod 2^128."""
    return _mulhi64(al, bl) + al * bh + ah * bl, al * bl


@njit(inline="always", **JIT)
def add128(ah, al, bh, bl):
    """(hi, lo) of (ah:al) + (bh:bl) mod 2^128."""
    lo = al + bl
    return ah + bh + (np.uint64(1) if lo < al else np.uint64(0)), lo


@njit(inline="always", **JIT)
def xsl_rr(hi, lo):
    """PCG64's output of the state hi:lo: (hi ^ lo) rotated right by the top 6 bits of hi."""
    x = hi ^ lo
    rot = hi >> np.uint64(58)
    return (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))


@njit(**JIT)
def pcg_next64(st):
    """Advance the PCG64 state st (6,) and return the next 64-bit output."""
    mh, ml = mul128(st[0], st[1], PCG_MUL_HI, PCG_MUL_LO)
    hi2, lo2 = add128(mh, ml, st[2], st[3])
    st[0] = hi2
    st[1] = lo2
    return xsl_rr(hi2, lo2)


@njit(**JIT)
def pcg_next32(st):
    """numpy's next_uint32 of PCG64: the low half of a fresh output, the high half buffered."""
    if st[4] != 0:
        st[4] = 0
        return st[5]
    v = pcg_next64(st)
    st[4] = 1
    st[5] = v >> np.uint64(32)
    return v & np.uint64(0xFFFFFFFF)


def draw_double(g):
    """Generator.random() of the stream g, a PCG64 state array."""


@overload(draw_double)
def _draw_double(g):
    if isinstance(g, types.Array):
        return lambda g: np.float64(pcg_next64(g) >> np.uint64(11)) * (1.0 / 9007199254740992.0)


def draw_index(g, n):
    """Generator.integers(0, n) of the stream g, a PCG64 state array (n <= 2^32)."""


@overload(draw_index)
def _draw_index(g, n):
    if isinstance(g, types.Array):
        def impl(g, n):
            if n == 1:  # numpy returns the lower bound without drawing
                return 0
            rng_excl = np.uint64(n)
            m = pcg_next32(g) * rng_excl
            leftover = m & np.uint64(0xFFFFFFFF)
            if leftover < rng_excl:
                threshold = (np.uint64(0xFFFFFFFF) - (rng_excl - np.uint64(1))) % rng_excl
                while leftover < threshold:
                    m = pcg_next32(g) * rng_excl
                    leftover = m & np.uint64(0xFFFFFFFF)
            return np.int64(m >> np.uint64(32))
        return impl


@njit(**JIT)
def pcg_interval(st, mx):
    """numpy's ``random_interval(bitgen, max)``: uniform on 0..mx by masked rejection (the draw
    of ``Generator.shuffle`` / ``permutation``), on 32-bit draws as numpy for mx < 2^32 (here mx
    is a population index; numpy's 64-bit branch for larger mx is not needed)."""
    if mx == 0:  # numpy returns 0 without drawing
        return np.int64(0)
    m = np.uint64(mx)
    mask = m
    mask |= mask >> np.uint64(1)
    mask |= mask >> np.uint64(2)
    mask |= mask >> np.uint64(4)
    mask |= mask >> np.uint64(8)
    mask |= mask >> np.uint64(16)
    v = pcg_next32(st) & mask
    while v > m:
        v = pcg_next32(st) & mask
    return np.int64(v)


@njit(**JIT)
def pcg_permutation(st, n, out):
    """out[:n] <- ``Generator.permutation(n)``: arange(n), then numpy's Fisher-Yates shuffle from
    the last position down to 1 (``_shuffle_raw`` with first = 1)."""
    for i in range(n):
        out[i] = i
    for i in range(n - 1, 0, -1):
        j = pcg_interval(st, i)
        t = out[i]
        out[i] = out[j]
        out[j] = t

_U64 = (1 << 64) - 1


def pcg_state(g: np.random.Generator) -> np.ndarray:
    """The (6,) uint64 state array of g's PCG64 bit generator (the inline stream's input)."""
    s = g.bit_generator.state
    if s["bit_generator"] != "PCG64":
        raise ValueError(f"the inline stream is PCG64, got {s['bit_generator']}")
    st, inc = s["state"]["state"], s["state"]["inc"]
    return np.array([st >> 64, st & _U64, inc >> 64, inc & _U64, s["has_uint32"], s["uinteger"]], np.uint64)


def set_pcg_state(g: np.random.Generator, st: np.ndarray) -> None:
    """Write the state array st (6,) back into g, which then continues the inline stream."""
    s = g.bit_generator.state
    s["state"]["state"] = (int(st[0]) << 64) | int(st[1])
    s["state"]["inc"] = (int(st[2]) << 64) | int(st[3])
    s["has_uint32"], s["uinteger"] = int(st[4]), int(st[5])
    g.bit_generator.state = s


@njit(**JIT)
def pcg_jump(inc_hi, inc_lo, d):
    """(A_hi, A_lo, C_hi, C_lo): d steps of PCG64 with increment inc_hi:inc_lo are s -> A s + C
    (mod 2^128), A = M^d, C = inc (M^{d-1} + ... + 1); numpy's ``pcg_advance_lcg_128`` without
    applying it."""
    am_h, am_l = np.uint64(0), np.uint64(1)
    ac_h, ac_l = np.uint64(0), np.uint64(0)
    m_h, m_l = PCG_MUL_HI, PCG_MUL_LO
    c_h, c_l = inc_hi, inc_lo
    while d > 0:
        if d & 1:
            am_h, am_l = mul128(am_h, am_l, m_h, m_l)
            th, tl = mul128(ac_h, ac_l, m_h, m_l)
            ac_h, ac_l = add128(th, tl, c_h, c_l)
        m1_h, m1_l = add128(m_h, m_l, np.uint64(0), np.uint64(1))  # c <- (m + 1) c, m <- m^2: the map twice
        c_h, c_l = mul128(m1_h, m1_l, c_h, c_l)
        m_h, m_l = mul128(m_h, m_l, m_h, m_l)
        d >>= 1
    return am_h, am_l, ac_h, ac_l
