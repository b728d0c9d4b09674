"""The DE operators of MDE-IIP-NDSM: the distinct indices r1..r4, the nine variants of DC eq. 26
(mutation x crossover), the crossover masks and the bound handling, drawing from the stream in the
order and shapes of ``optimisers.de_variants``.

The distinct-index samplers are ``optimiser.index_sampler``'s: ``distinct_indices_sequential``
(one ``integers`` draw per index) and argsort's (NP, NP) uniform block, drawn row by row
(``distinct_indices``) or, on the inline stream, with its rows in lockstep
(``distinct_indices_lanes``); ``draw_distinct`` picks one.
"""
from __future__ import annotations

import numpy as np
from numba import njit, types
from numba.extending import overload

from motorde.kernels.dc.codes import (BH_CONSTRAINT, BH_REFLECT, BH_RESAMPLE, CROSS_BIN, CROSS_NONE,
    DIR_FEASIBILITY_RULES, DIR_PARETO_CROWDING, DIR_RANKING, JIT, MUT_BEST_1, MUT_CURRENT_TO_BEST_1,
    MUT_CURRENT_TO_RAND_1, MUT_RAND_1, SAMPLER_SEQUENTIAL)
from motorde.kernels.dc.rng import (PCG_MUL_HI, PCG_MUL_LO, add128, draw_double, draw_index, mul128, pcg_jump,
    xsl_rr)
from motorde.kernels.dc.scalar import dominates2, nan_last_less


# --- DE operators ------------------------------------------------------------------------

@njit(**JIT)
def distinct_indices_sequential(rng, n_pop, k, R):
    """Fill R (n_pop, >= k) with indices distinct per row and != the row (r1, r2, r3[, r4]), as
    ``de_variants.distinct_indices_sequential`` does: column c is one ``integers(n_pop - 1 - c)``
    draw per row, all rows' r1 first, then all rows' r2, ...; each draw is then stepped over the
    row's taken indices (the row itself and its earlier columns) in ascending order.

    The draws do not depend on the rows' indices, so they are all drawn first (the reference's
    order) and each row is mapped afterwards, branch-free: a draw is stepped by adding its
    comparisons with the row's taken indices kept sorted by min/max (k <= 4), where a branch per
    comparison would be mispredicted half the time (it is a random outcome).
    """
    for c in range(k):
        m = n_pop - 1 - c
        for i in range(n_pop):
            R[i, c] = draw_index(rng, m)
    for i in range(n_pop):
        a = np.int64(i)
        u0 = R[i, 0]
        u0 += np.int64(u0 >= a)
        R[i, 0] = u0
        if k > 1:  # taken: lo <= hi
            lo = min(a, u0)
            hi = max(a, u0)
            u1 = R[i, 1]
            u1 += np.int64(u1 >= lo)
            u1 += np.int64(u1 >= hi)
            R[i, 1] = u1
            if k > 2:  # taken: s0 <= s1 <= s2
                s0 = min(lo, u1)
                s1 = max(lo, min(hi, u1))
                s2 = max(hi, u1)
                u2 = R[i, 2]
                u2 += np.int64(u2 >= s0)
                u2 += np.int64(u2 >= s1)
                u2 += np.int64(u2 >= s2)
                R[i, 2] = u2
                if k > 3:  # taken: t0 <= t1 <= t2 <= t3
                    t0 = min(s0, u2)
                    t1 = max(s0, min(s1, u2))
                    t2 = max(s1, min(s2, u2))
                    t3 = max(s2, u2)
                    u3 = R[i, 3]
                    u3 += np.int64(u3 >= t0)
                    u3 += np.int64(u3 >= t1)
                    u3 += np.int64(u3 >= t2)
                    u3 += np.int64(u3 >= t3)
                    R[i, 3] = u3


@njit(**JIT)
def distinct_indices(rng, n_pop, k, R):
    """``de_variants.distinct_indices_argsort``: fill R (n_pop, >= k) with indices distinct per
    row and != the row (r1, r2, r3[, r4]).

    Consumes the (n_pop, n_pop) uniform keys of the reference, row by row, and keeps the k
    smallest of each row with the diagonal excluded, ties to the lower index: the first k of
    the reference's stable argsort. One pass with a sorted top-k list instead of a sort, since
    k <= 4 and this runs NP x NP times per generation.
    """
    top_key = np.empty(4)
    for i in range(n_pop):
        m = 0  # entries in the top-k list, kept sorted by (key, index)
        for j in range(n_pop):
            kj = draw_double(rng)  # drawn for j == i too: the reference draws the whole row
            if j == i:
                continue
            if m == k and not kj < top_key[k - 1]:
                continue  # ties keep the earlier (lower) index, as a stable sort does
            pos = m if m < k else k - 1
            while pos > 0 and kj < top_key[pos - 1]:
                if pos < k:
                    top_key[pos] = top_key[pos - 1]
                    R[i, pos] = R[i, pos - 1]
                pos -= 1
            top_key[pos] = kj
            R[i, pos] = j
            if m < k:
                m += 1


# --- the (NP, NP) uniform block, its draws computed in parallel ------------------------------
# PCG64's state is an LCG, s_{n+1} = M s_n + c (mod 2^128), so d steps at once are one affine map
# s_{n+d} = M^d s_n + c (M^{d-1} + ... + 1): ``pcg_jump``, O'Neill's advance by squaring. A row of
# the block is NP consecutive draws, so with every row's first state known (NP jumps of NP steps)
# the rows are independent LCG streams advanced in lockstep, column by column: a loop over rows
# that LLVM vectorises, where one serial 128-bit chain (~2.8 ns a draw here) could not be.
_M32 = np.uint64(0xFFFFFFFF)
_PCG_MUL_LO0 = np.uint64(int(PCG_MUL_LO) & 0xFFFFFFFF)   # the 32-bit limbs of PCG_MUL_LO: the
_PCG_MUL_LO1 = np.uint64(int(PCG_MUL_LO) >> 32)          # high half of lo * PCG_MUL_LO in lanes


@njit(**JIT)
def distinct_indices_lanes(st, n_pop, k, R):
    """:func:`distinct_indices` on the inline PCG64 stream, branch-free, with the rows of the
    (n_pop, n_pop) block drawn in lockstep.

    Each uniform key is the 53-bit integer behind ``random()`` (the double is that integer times
    2^-53, so the two orders agree, ties included), so the keys are compared as integers. Row
    i's draws are state steps i n_pop + 1 .. (i + 1) n_pop of st, so lane i starts from the
    state i jumps of n_pop steps on (``pcg_jump``) and takes one plain PCG64 step per column j;
    the loop over lanes, innermost, is vectorised (4 lanes a ymm register with AVX-512 VL:
    vpmullq, vpmuludq for the high half, vprorvq for the output rotation, vpminuq / vpmaxuq).
    The lane count is rounded up to a multiple of 4, so no scalar remainder runs: the extra
    lanes draw past the block and are thrown away. Keys are unsigned, the 53 bits of ``random()``
    left in place with the column below them, (next64 & ~0x7FF) | j: one unsigned comparison
    orders by key, then index, the stable argsort's order (needs n_pop <= 2048); the diagonal is
    the largest value, never kept; the four smallest of a row are kept by min/max insertion.
    Afterwards st is the state after the block's n_pop^2 draws (the last lane's), as if drawn one
    by one. R (n_pop, >= k) int64.
    """
    big = np.uint64(0xFFFFFFFFFFFFFFFF)
    n_lanes = (n_pop + 3) & ~3
    S = np.empty((6, n_lanes), np.uint64)      # one allocation: this runs every generation
    H, L = S[0], S[1]                          # each lane's state, high and low half
    A0, A1, A2, A3 = S[2], S[3], S[4], S[5]    # each row's four smallest keys so far, sorted
    S[2:] = big
    inc_h, inc_l = st[2], st[3]
    jh, jl, ch, cl = pcg_jump(inc_h, inc_l, n_pop)
    h, l = st[0], st[1]
    for i in range(n_lanes):
        H[i] = h
        L[i] = l
        th, tl = mul128(jh, jl, h, l)
        h, l = add128(th, tl, ch, cl)
    for j in range(n_pop):
        jj = np.uint64(j)  # uint64 | int64 would be float64 in numba
        for i in range(n_lanes):
            lo = L[i]
            hi = H[i]
            # lo * M_lo in full from 32-bit limbs (vpmuludq; vectors have no 64x64->128 multiply)
            a0 = lo & _M32
            a1 = lo >> np.uint64(32)
            p00 = a0 * _PCG_MUL_LO0
            t = a0 * _PCG_MUL_LO1 + (p00 >> np.uint64(32))
            u = a1 * _PCG_MUL_LO0 + (t & _M32)
            mhi = a1 * _PCG_MUL_LO1 + (t >> np.uint64(32)) + (u >> np.uint64(32))
            nlo = (u << np.uint64(32)) | (p00 & _M32)
            hi2, lo2 = add128(mhi + lo * PCG_MUL_HI + hi * PCG_MUL_LO, nlo, inc_h, inc_l)
            L[i] = lo2
            H[i] = hi2
            v = (xsl_rr(hi2, lo2) & np.uint64(0xFFFFFFFFFFFFF800)) | jj
            if i == j:
                v = big
            a0_, a1_, a2_, a3_ = A0[i], A1[i], A2[i], A3[i]
            A3[i] = max(a2_, min(a3_, v))
            A2[i] = max(a1_, min(a2_, v))
            A1[i] = max(a0_, min(a1_, v))
            A0[i] = min(a0_, v)
    st[0] = H[n_pop - 1]
    st[1] = L[n_pop - 1]
    for i in range(n_pop):
        R[i, 0] = A0[i] & np.uint64(2047)
        if k > 1:
            R[i, 1] = A1[i] & np.uint64(2047)
        if k > 2:
            R[i, 2] = A2[i] & np.uint64(2047)
        if k > 3:
            R[i, 3] = A3[i] & np.uint64(2047)


def draw_distinct(g, n_pop, k, R, sampler):
    """The distinct indices of ``de_variants.distinct_indices`` by ``sampler`` (SAMPLER_*) from the
    stream g, a PCG64 state array. argsort: rows in lockstep (n_pop <= 2048, the packed keys' limit),
    row by row otherwise; the same indices from the same stream consumption."""


@overload(draw_distinct)
def _draw_distinct(g, n_pop, k, R, sampler):
    if isinstance(g, types.Array):
        def impl(g, n_pop, k, R, sampler):
            if sampler == SAMPLER_SEQUENTIAL:
                distinct_indices_sequential(g, n_pop, k, R)
            elif n_pop <= 2048:
                distinct_indices_lanes(g, n_pop, k, R)
            else:
                distinct_indices(g, n_pop, k, R)
        return impl


@njit(**JIT)
def binomial_mask(rng, n_pop, dim, CR, M):
    """M (n_pop, dim) bool: rand < CR or j = j_rand. Draws the uniforms first, then j_rand."""
    for i in range(n_pop):
        for j in range(dim):
            M[i, j] = draw_double(rng) < CR
    for i in range(n_pop):
        M[i, draw_index(rng, dim)] = True


@njit(**JIT)
def exponential_mask(rng, n_pop, dim, CR, M):
    """M (n_pop, dim) bool, Storn & Price exponential crossover (starts first, then the runs)."""
    start = np.empty(n_pop, np.int64)
    for i in range(n_pop):
        start[i] = draw_index(rng, dim)
    length = np.empty(n_pop, np.int64)
    for i in range(n_pop):
        L = 1
        alive = True
        for j in range(dim - 1):
            ok = draw_double(rng) < CR
            alive = alive and ok
            if alive:
                L += 1
        length[i] = L
    for i in range(n_pop):
        for j in range(dim):
            M[i, j] = ((j - start[i]) % dim) < length[i]


@njit(**JIT)
def rank_before(p, q, feas, sec):
    """Member p precedes q in ``constrained_order``: feasible first, then ``sec``, then index."""
    if feas[p] != feas[q]:
        return feas[p]
    if nan_last_less(sec[p], sec[q]):
        return True
    if nan_last_less(sec[q], sec[p]):
        return False
    return p < q


@njit(**JIT)
def dir_before(dmode, q, p, feas, sec, viol, J, prank, pcrowd):
    """Member q strictly precedes p in rand/2/dir's order (``mde.dir_precedence``, dmode one of
    DIR_*): the constrained order of the ranking (feasible, sec, index); the constrained rank
    prank, then the larger crowding pcrowd; Algorithm 2's pairwise rules (feasible, smaller
    violation, Pareto dominance); never (the order of the draw)."""
    if dmode == DIR_RANKING:
        return rank_before(q, p, feas, sec)
    if dmode == DIR_PARETO_CROWDING:
        return prank[q] < prank[p] or (prank[q] == prank[p] and pcrowd[q] > pcrowd[p])
    if dmode == DIR_FEASIBILITY_RULES:
        if feas[q] != feas[p]:
            return feas[q]
        if not feas[q]:
            return viol[q] < viol[p]
        return dominates2(J[q, 0], J[q, 1], J[p, 0], J[p, 1])
    return False


@njit(**JIT)
def mutate(kind, X, R, best, feas, sec, F, K, V, dmode, viol, J, prank, pcrowd):
    """Mutant vectors V (NP, 6) of DC eq. 26 from X (NP, 6) and indices R (NP, >= n_indices).

    best: index of x_best. feas/sec: feasibility and secondary ranking key; with dmode, viol,
    J and the constrained ranks and crowding prank/pcrowd (DIR_PARETO_CROWDING only) they define
    the order f(w1) < f(w2) of rand/2/dir (:func:`dir_before`). Expressions are those of the
    reference, term by term.
    """
    n_pop, dim = X.shape
    hF = 0.5 * F
    for i in range(n_pop):
        if kind == MUT_RAND_1:
            for j in range(dim):
                V[i, j] = X[R[i, 0], j] + F * (X[R[i, 1], j] - X[R[i, 2], j])
        elif kind == MUT_BEST_1:
            for j in range(dim):
                V[i, j] = X[best, j] + F * (X[R[i, 0], j] - X[R[i, 1], j])
        elif kind == MUT_CURRENT_TO_RAND_1:
            for j in range(dim):
                V[i, j] = X[i, j] + K * (X[R[i, 2], j] - X[i, j]) + F * (X[R[i, 0], j] - X[R[i, 1], j])
        elif kind == MUT_CURRENT_TO_BEST_1:
            for j in range(dim):
                V[i, j] = X[i, j] + K * (X[best, j] - X[i, j]) + F * (X[R[i, 0], j] - X[R[i, 1], j])
        else:  # MUT_RAND_2_DIR
            a, b, c, d = R[i, 0], R[i, 1], R[i, 2], R[i, 3]
            if dir_before(dmode, b, a, feas, sec, viol, J, prank, pcrowd):
                w1, w2 = b, a
            else:
                w1, w2 = a, b
            if dir_before(dmode, d, c, feas, sec, viol, J, prank, pcrowd):
                w3, w4 = d, c
            else:
                w3, w4 = c, d
            for j in range(dim):
                V[i, j] = X[w1, j] + hF * (X[w1, j] - X[w2, j] + X[w3, j] - X[w4, j])


@njit(**JIT)
def crossover(M, V, X, U):
    """U = where(M, V, X), all (NP, 6)."""
    n_pop, dim = X.shape
    for i in range(n_pop):
        for j in range(dim):
            U[i, j] = V[i, j] if M[i, j] else X[i, j]


@njit(**JIT)
def repair(U, lower, upper, mode, rng):
    """Bound handling of reading note 5 on U (NP, 6), in place. ``resample`` always draws the
    full (NP, 6) block of uniforms, as the reference does, so the stream does not depend on U."""
    n_pop, dim = U.shape
    if mode == BH_CONSTRAINT:
        return
    if mode == BH_RESAMPLE:
        for i in range(n_pop):
            for j in range(dim):
                fresh = lower[j] + draw_double(rng) * (upper[j] - lower[j])
                if U[i, j] < lower[j] or U[i, j] > upper[j]:
                    U[i, j] = fresh
        return
    for i in range(n_pop):
        for j in range(dim):
            v = U[i, j]
            if mode == BH_REFLECT:
                if v < lower[j]:
                    v = 2 * lower[j] - v
                if v > upper[j]:
                    v = 2 * upper[j] - v
            # np.clip propagates NaN, max/min written so that NaN stays NaN
            if v < lower[j]:
                v = lower[j]
            if v > upper[j]:
                v = upper[j]
            U[i, j] = v


@njit(**JIT)
def trial_vectors(rng, mut, cross, n_idx, sampler, X, best, feas, sec, F, K, CR, R, V, M, U, dmode, viol, J, prank,
                  pcrowd):
    """U (NP, 6) <- mutation (DC eq. 26) plus crossover of the whole population X (NP, 6)
    (``de_variants.trial_vectors``); sampler: SAMPLER_*. R (NP, 4), V (NP, 6), M (NP, 6) bool: scratch;
    dmode, viol, J, prank, pcrowd: rand/2/dir's order (:func:`mutate`)."""
    n_pop, dim = X.shape
    draw_distinct(rng, n_pop, n_idx, R, sampler)
    if cross == CROSS_NONE:  # the mutants are the trial vectors
        mutate(mut, X, R, best, feas, sec, F, K, U, dmode, viol, J, prank, pcrowd)
        return
    mutate(mut, X, R, best, feas, sec, F, K, V, dmode, viol, J, prank, pcrowd)
    if cross == CROSS_BIN:
        binomial_mask(rng, n_pop, dim, CR, M)
        crossover(M, V, X, U)
    else:
        exponential_mask(rng, n_pop, dim, CR, M)
        crossover(M, V, X, U)
