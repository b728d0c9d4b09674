"""numba kernels for the DC-motor on-line tuning loop (Algorithm 1 around MDE-IIP-NDSM, and
around NSGA-II or PSO for Exp 4).

Every kernel mirrors a numpy reference function, and the whole run is composed of them the way
the reference is (``tests/kernels/test_kernels_match_reference.py`` checks each one; the
NSGA-II / PSO ones ``tests/kernels/test_nsga2_kernels.py``, ``test_pso_kernels.py`` and
``tests/families/dc_motor/test_exp4_whole_run.py``):

============================  =============================================================================
kernel                        numpy reference
============================  =============================================================================
``control_u``                 ``controllers.inverse_dynamics.control`` (DC eq. 2) + acceleration
``eq28_filter``               ``controllers.parameter_filter.eq28_filter`` (DC eq. 28)
``filter_state``              ``controllers.parameter_filter.filter_state``
``plant_step``                ``plants.dc_motor.euler_step`` (DC eq. 1)
``evaluate_window``           ``DCWindowProblem.evaluate`` + ``core.problem.violation``
``window_problem``            ``WindowData`` + ``ControlContext`` of ``dc_motor.closed_loop``
``evaluate_rows``             ``core.problem.evaluate_population`` on a ``DCWindowProblem``
``distinct_indices_sequential`` ``de_variants.distinct_indices_sequential`` (the default sampler)
``distinct_indices``          ``de_variants.distinct_indices_argsort`` (``distinct_indices_pcg``: branch-free;
                              ``distinct_indices_lanes``: rows drawn in lockstep, ``pcg_jump``)
``evaluate_window_into``      ``evaluate_window``, optionally in lockstep by ``evaluate_window_simd``
``binomial_mask``             ``de_variants.binomial_mask``
``exponential_mask``          ``de_variants.exponential_mask``
``mutate``                    the five mutations of ``de_variants`` (9 variants = mutation x crossover)
``trial_vectors``             ``de_variants.trial_vectors``
``repair``                    ``de_variants.repair``
``rank_secondary``            ``decision.ranking_key`` + ``constrained_order`` (as a comparison)
``child_survives``            ``selection.child_survives``
``merge``                     ``selection.merge``
``archive_update``            ``archive.update_archive``
``archive_insert``            ``archive.update_archive`` of selected rows (MDE: the replaced ones)
``front_mask``                ``online._front_of``
``lp_distance``               ``decision.lp_distance`` (DC eq. 27)
``choose``                    ``decision.choose``
``mde_generation``            one generation of ``mde.mde_optimise`` (its loop: ``solve_window``)
``reevaluate_memory``         ``online.solve_window``: memory re-evaluation (reading note 6)
``lp_best_mask``              ``online._lp_best``
``cap_memory``                ``online.solve_window``: ``memory.cap``
``induced_population``        ``online.solve_window``: the induced initial population
``decide``                    ``online.solve_window``: the decision and the front
``solve_window``              ``online.solve_window`` with MDE, NSGA-II or PSO
``run_closed_loop``           ``experiments.dc_motor.closed_loop`` (algorithm "mde")
``pcg_permutation``           ``Generator.permutation`` (numpy's shuffle)
``np_scalar_power``           ``core.portable.power`` (libm's pow beyond numpy's special exponents)
``power_into``                ``core.portable.power`` on an array
``constrained_rank_into``     ``nsga2.constrained_rank`` (``front_ranks``: ``pareto.nondominated_sort``)
``crowding_into``             ``nsga2.crowding_distance``
``survivor_order``            the order of ``nsga2.survive``
``tournament_into``           ``nsga2.tournament``
``sbx_into``                  ``nsga2.sbx``
``polynomial_mutation_into``  ``nsga2.polynomial_mutation``
``nsga2_generation``          one generation of ``nsga2.nsga2_optimise``
``truncate_leaders``          ``pso.truncate_by_crowding``
``choose_leaders_into``       ``pso.choose_leaders``
``pso_generation``            one generation of ``pso.pso_optimise`` (``better_by_feasibility``, ``merge``)
``moo_generations``           ``nsga2.nsga2_optimise`` / ``pso.pso_optimise``
``nondominated_rank``         ``pareto.nondominated_sort`` (the Python-loop engine, ``moo_kernels``)
``crowding_finite``           ``nsga2.crowding_distance`` (the Python-loop engine, ``moo_kernels``)
``run_closed_loop_moo``       ``experiments.dc_motor.closed_loop`` (algorithms "nsga2", "pso")
============================  =============================================================================

The config reaches ``run_closed_loop`` / ``run_closed_loop_moo`` as option codes
(``experiments.dc_motor_fast``); both run the one compiled loop ``closed_loop``, which picks the
optimiser's generations when compiling, by the type of its settings (``optimise_window``).

Randomness: the kernels draw in exactly the order and shape the numpy reference does, so the
random stream is the same number for number; only floating-point summation order differs (see
``evaluate_window``). They take either the run's ``numpy.random.Generator`` itself (numba >= 0.56
types Generator objects; today's engine, kept as the benchmark baseline) or a copy of its PCG64
state, on which ``draw_double`` / ``draw_index`` / ``draw_distinct`` compute numpy's numbers
inline (``pcg_state``, ``set_pcg_state``; tests/kernels/test_pcg_stream.py).

Speed without changing a float (issue 15, docs/performance.md): ``distinct_indices_lanes`` draws
the uniform block's rows as PCG64 streams in lockstep (each jumped ahead to its first draw) and
selects the distinct indices branch-free on packed integer keys, and ``evaluate_window_simd``
evaluates the window's objectives, constraints and violation for up to 32 candidates in lockstep
(structure of arrays, vectorised), both with the reference's operations in the reference's order
per candidate (tests/kernels/test_dc_simd.py, test_dc_simd_constraints.py,
test_distinct_indices_lanes.py).

All of this module's compiled code lives in this one file on purpose: numba's on-disk cache
(``cache=True``) only checks the timestamp of the file a function is defined in, so a kernel
calling into another edited module could silently keep stale machine code.

Every function uses ``error_model="numpy"``: a zero pb2*pb5 must give +-inf/NaN (an infeasible
candidate, as in the reference) rather than raise ZeroDivisionError.
"""
from __future__ import annotations

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic, overload

# --- option codes ---------------------------------------------------------------------------
# A string option reaches the kernel as its position in its option list, which is defined once
# outside this module (which imports nothing of motorde): ``experiments.dc_motor_fast.KERNEL_CODED``
# names each list and the constant prefix below, and tests/families/dc_motor/test_dc_option_codes.py
# checks that every constant equals the position of its value and that every value has one.
# integer options, indices into ``iopt``
I_NP, I_GMAX, I_NW, I_N, I_TIMING, I_ACC, I_CLIPU, I_CONSTRAINT_U, I_BOUNDS, I_VIOL = range(10)
I_RANKING, I_TIE, I_SURVIVAL, I_MUT, I_CROSS, I_NIDX, I_NEED_ORDER, I_MEM, I_REEVAL = range(10, 19)
I_NSEEDMAX, I_SEEDPREV, I_RULE, I_SET, I_FILTER, I_FINIT, I_UOVER, I_CAP, I_NDSCOUNT = range(19, 28)
I_SAMPLER, I_DIRORDER = 28, 29
N_IOPT = 30
# float options, indices into ``fopt``
F_DT, F_UINIT, F_KP, F_KD, F_WREF, F_SIGN, F_UMIN, F_UMAX, F_F, F_K, F_CR = range(11)
F_W1, F_W2, F_ETA, F_ALPHA, F_DIVERGE = range(11, 16)
N_FOPT = 16

MUT_RAND_1, MUT_BEST_1, MUT_CURRENT_TO_RAND_1, MUT_CURRENT_TO_BEST_1, MUT_RAND_2_DIR = range(5)  # MUTATIONS
CROSS_BIN, CROSS_EXP, CROSS_NONE = range(3)                             # de_variants.CROSSOVERS
TIMING_CURRENT, TIMING_DELAYED = range(2)                               # dc_options.TIMINGS
ACC_MODEL, ACC_DIFFERENCE, ACC_PLANT = range(3)                         # ACCELERATION_ESTIMATES
CU_APPLIED, CU_RAW = range(2)                                           # dc_options.CONSTRAINT_U
UOVER_NEXT, UOVER_WINDOW = range(2)                                     # dc_options.CONSTRAINT_U_OVER
BH_CONSTRAINT, BH_CLIP, BH_REFLECT, BH_RESAMPLE = range(4)              # de_variants.BOUNDS_HANDLING
VM_COUNT, VM_MAGNITUDE = range(2)                                       # core.problem.VIOLATION_MEASURES
RANK_LP, RANK_J1 = range(2)                                             # decision.RANKINGS
TIE_COIN, TIE_PARENT, TIE_CHILD = range(3)                              # selection.TIE_RULES
SURV_PARETO, SURV_J1 = range(2)                                         # selection.SURVIVAL
RULE_LP, RULE_MIN_J1 = range(2)                                         # decision.DECISION_RULES
SET_ARCHIVE, SET_POPULATION = range(2)                                  # dc_options.DECISION_SETS
FILT_EMA, FILT_TWO_TAP, FILT_NONE = range(3)                           # FILTER_KINDS
FINIT_FIRST, FINIT_ZERO = range(2)                                      # FILTER_INITS
SEEDPREV_FILTERED, SEEDPREV_RAW, SEEDPREV_NONE = range(3)               # dc_options.SEED_PREVIOUS
NDSCOUNT_END, NDSCOUNT_START = range(2)                                 # dc_options.NDS_COUNTS
SAMPLER_SEQUENTIAL, SAMPLER_ARGSORT = range(2)                          # de_variants.INDEX_SAMPLERS
DIR_RANKING, DIR_PARETO_CROWDING, DIR_FEASIBILITY_RULES, DIR_DRAW = range(4)  # de_variants.DIR_ORDERS

N_CON = 14  # [g1, g2, g3 (6), g4 (6)], DCWindowProblem's column layout
D = 6       # n_var, p_bar = [pb1..pb6]

_JIT = dict(cache=True, error_model="numpy")

# --- the run's random stream, drawn inline ------------------------------------------------
# numpy's PCG64 (128-bit LCG, XSL-RR output; Generator.random = (next64 >> 11) * 2^-53,
# Generator.integers(0, n) for n <= 2^32 = Lemire's method on the buffered 32-bit halves) written
# out, so a draw is a few integer instructions instead of a call into the bit generator. The
# state is a (6,) uint64 array [state_hi, state_lo, inc_hi, inc_lo, has_uint32, uinteger], read
# from and written back to the Generator around the kernel (``pcg_state`` / ``set_pcg_state``):
# the stream is the Generator's, number for number (tests/kernels/test_pcg_stream.py).
# ``run_closed_loop`` runs on either: the Generator itself is today's engine, kept as the
# baseline of bench/bench_dc_motor.py.

@intrinsic
def _mulhi64(typingctx, a, b):
    """High 64 bits of the 128-bit product of two uint64 (one mul instruction)."""
    sig = types.uint64(types.uint64, types.uint64)

    def codegen(context, builder, signature, args):
        i128 = ir.IntType(128)
        p = builder.mul(builder.zext(args[0], i128), builder.zext(args[1], i128))
        return builder.trunc(builder.lshr(p, ir.Constant(i128, 64)), ir.IntType(64))

    return sig, codegen


_PCG_MUL_HI = np.uint64(2549297995355413924)   # numpy's PCG_DEFAULT_MULTIPLIER_128
_PCG_MUL_LO = np.uint64(4865540595714422341)


@njit(**_JIT)
def _mul128(ah, al, bh, bl):
    """(hi, lo) of the 128-bit product (ah:al) (bh:bl) mod 2^128."""
    return _mulhi64(al, bl) + al * bh + ah * bl, al * bl


@njit(inline="always", **_JIT)
def _add128(ah, al, bh, bl):
    """(hi, lo) of (ah:al) + (bh:bl) mod 2^128."""
    lo = al + bl
    return ah + bh + (np.uint64(1) if lo < al else np.uint64(0)), lo


@njit(inline="always", **_JIT)
def _xsl_rr(hi, lo):
    """PCG64's output of the state hi:lo: (hi ^ lo) rotated right by the top 6 bits of hi."""
    x = hi ^ lo
    rot = hi >> np.uint64(58)
    return (x >> rot) | (x << ((np.uint64(64) - rot) & np.uint64(63)))


@njit(**_JIT)
def pcg_next64(st):
    """Advance the PCG64 state st (6,) and return the next 64-bit output."""
    mh, ml = _mul128(st[0], st[1], _PCG_MUL_HI, _PCG_MUL_LO)
    hi2, lo2 = _add128(mh, ml, st[2], st[3])
    st[0] = hi2
    st[1] = lo2
    return _xsl_rr(hi2, lo2)


@njit(**_JIT)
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
    """Generator.random() of g: a numpy Generator or a PCG64 state array."""


@overload(draw_double)
def _draw_double(g):
    if isinstance(g, types.Array):
        return lambda g: np.float64(pcg_next64(g) >> np.uint64(11)) * (1.0 / 9007199254740992.0)
    return lambda g: g.random()


def draw_index(g, n):
    """Generator.integers(0, n) of g (n <= 2^32)."""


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
    return lambda g, n: g.integers(0, n)


@njit(**_JIT)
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


@njit(**_JIT)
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


# --- powers that do not depend on the CPU ---------------------------------------------------
# ``x ** e`` compiles to a call of the C library's pow (numba has no SVML here: the warm-up checks
# ``numba.config.USING_SVML``), which does not depend on the CPU's vector width, whereas
# np.power picks its loop by CPU (SVML on AVX-512). The numpy references call
# ``core.portable.power`` (np.float_power, the C library's pow, beyond the same special
# exponents), so reference and kernel agree on every machine (docs/reproduction.md, "Same numbers
# on another machine").

# --- small scalar helpers ----------------------------------------------------------------

@njit(**_JIT)
def np_scalar_power(x: float, e: float) -> float:
    """``core.portable.power`` of one float: the C library's ``pow``, except the exponents -1, 0,
    0.5, 1, 2, which are the exact operations numpy's ``ndarray ** float`` uses for them
    (reciprocal, ones, sqrt, copy, square). Neither depends on the CPU; see the section above.
    """
    if e == 2.0:
        return x * x
    if e == 0.5:
        return np.sqrt(x)
    if e == 1.0:
        return x
    if e == 0.0:
        return 1.0
    if e == -1.0:
        return 1.0 / x
    return x ** e


@njit(**_JIT)
def power_into(x, e, out, n):
    """out[:n] = ``core.portable.power(x[:n], e)`` (x and out may be the same array)."""
    for t in range(n):
        out[t] = np_scalar_power(x[t], e)


@njit(**_JIT)
def nan_last_less(a: float, b: float) -> bool:
    """``a < b`` in numpy's sort order, where NaN sorts after everything."""
    if np.isnan(a):
        return False
    if np.isnan(b):
        return True
    return a < b


@njit(**_JIT)
def dominates2(a0: float, a1: float, b0: float, b1: float) -> bool:
    """Definition 4 for M = 2 (minimisation): a <= b componentwise and a < b somewhere."""
    return a0 <= b0 and a1 <= b1 and (a0 < b0 or a1 < b1)


# --- controller: DC eq. 2 and the DC eq. 28 filter -------------------------------------------

@njit(**_JIT)
def eq28_filter(alpha: float, raw: float, previous: float) -> float:
    """DC eq. 28 for one component: alpha raw + (1 - alpha) previous (``parameter_filter.eq28_filter``)."""
    return alpha * raw + (1.0 - alpha) * previous


@njit(**_JIT)
def filter_state(kind, prev_applied, prev_raw, state):
    """state (6,) <- what DC eq. 28 blends with (``parameter_filter.filter_state``): the previous
    applied p_bar (FILT_EMA) or raw choice (FILT_TWO_TAP). Not called for FILT_NONE."""
    if kind == FILT_EMA:
        state[:] = prev_applied
    else:
        state[:] = prev_raw


@njit(**_JIT)
def control_u(q1, q2, q3, q4, q5, q6, xs1, xs2, x2p, pt, acc_mode, dt, kp, kd, w_ref, sign):
    """DC eq. 2 for one (filtered) p_bar = (q1..q6) at a measured state with speed xs1 and current
    xs2; x2p: the speed one sample earlier, pt (6,): true p (acceleration "plant")."""
    if acc_mode == ACC_MODEL:
        acc = -q1 * xs1 + q2 * xs2 - q6
    else:
        acc = window_acceleration(acc_mode, xs1, xs2, x2p, pt, dt)
    return control_with(q1, q2, q3, q4, q5, q6, xs1, xs2, acc, kp, kd, w_ref, sign)


@njit(inline="always", **_JIT)
def window_acceleration(acc_mode, xs1, xs2, x2p, pt, dt):
    """The acceleration of :func:`control_u` that does not depend on the candidate
    (ACC_DIFFERENCE, ACC_PLANT): one value per sample for all candidates."""
    if acc_mode == ACC_DIFFERENCE:
        return (xs1 - x2p) / dt
    return -pt[0] * xs1 + pt[1] * xs2 - pt[5]


@njit(inline="always", **_JIT)
def control_with(q1, q2, q3, q4, q5, q6, xs1, xs2, acc, kp, kd, w_ref, sign):
    """DC eq. 2 given the acceleration estimate acc (the body of :func:`control_u`)."""
    e = w_ref - xs1
    num = kp * e + kd * (-acc) + q1 * q2 * xs2 - q1 * q1 * xs1 + sign * q1 * q6
    return num / (q2 * q5) + q3 * xs1 / q5 + q4 * xs2 / q5



# --- the window evaluation in lockstep (structure of arrays) -------------------------------

# A chunk of the buffer: up to CHUNK candidates as the columns of rows of CHUNK floats. Its
# loops run over the number of candidates, known only at run time, which LLVM vectorises (AVX2
# here) with a scalar tail; over a constant 8 it unrolled the small loops completely and left
# them scalar, and padded 25 candidates to 32.
CHUNK = 32
R_P = 0      # 6 rows p1..p6
R_X = 6      # 3 rows x0..x2
R_S = 9      # 18 rows s_ij, i-major (s00, s01, s02, s10, ...)
R_J = 27     # J1, J2
C_Q = 29     # 6 rows q1..q6: p_bar after the DC eq. 28 filter
C_LO = 35    # lowest and highest control over the samples (u_lo, u_hi)
C_HI = 36
C_G = 37     # 14 rows g1, g2, g3 (6), g4 (6)
C_V = 51     # the violation
C_ROWS = 52
SIMD_BUFFER = C_ROWS * CHUNK


@njit(**_JIT)
def window_objectives_chunk(B, nc, n, x_start, u_win, x_meas, wq, dt):
    """J1, J2 (rows R_J..; DC eqs. 3-12) of the nc (<= CHUNK) candidates whose p_bar fill rows
    R_P.. of the chunk B.

    The loop body is :func:`evaluate_window_into`'s, operation for operation, with every state
    and sensitivity a row of B and the candidates as the inner loop: the rows sit at constant
    offsets in one array, so the compiler vectorises the loop (a dependence distance of CHUNK at most),
    and what is common to the window (u, the measured state, the weight) is loaded once per
    step for all candidates."""
    for l in range(nc):
        B[(R_X + 0) * CHUNK + l] = x_start[0]
        B[(R_X + 1) * CHUNK + l] = x_start[1]
        B[(R_X + 2) * CHUNK + l] = x_start[2]
        for q in range(18):
            B[(R_S + q) * CHUNK + l] = 0.0
        B[R_J * CHUNK + l] = 0.0
        B[(R_J + 1) * CHUNK + l] = 0.0
    for k in range(n):
        u = u_win[k]
        m0 = x_meas[k, 0]
        m1 = x_meas[k, 1]
        m2 = x_meas[k, 2]
        w = wq[k + 1]
        for l in range(nc):
            p1 = B[0 * CHUNK + l]; p2 = B[1 * CHUNK + l]; p3 = B[2 * CHUNK + l]
            p4 = B[3 * CHUNK + l]; p5 = B[4 * CHUNK + l]; p6 = B[5 * CHUNK + l]
            x0 = B[6 * CHUNK + l]; x1 = B[7 * CHUNK + l]; x2 = B[8 * CHUNK + l]
            s00 = B[9 * CHUNK + l]; s01 = B[10 * CHUNK + l]; s02 = B[11 * CHUNK + l]
            s10 = B[12 * CHUNK + l]; s11 = B[13 * CHUNK + l]; s12 = B[14 * CHUNK + l]
            s20 = B[15 * CHUNK + l]; s21 = B[16 * CHUNK + l]; s22 = B[17 * CHUNK + l]
            s30 = B[18 * CHUNK + l]; s31 = B[19 * CHUNK + l]; s32 = B[20 * CHUNK + l]
            s40 = B[21 * CHUNK + l]; s41 = B[22 * CHUNK + l]; s42 = B[23 * CHUNK + l]
            s50 = B[24 * CHUNK + l]; s51 = B[25 * CHUNK + l]; s52 = B[26 * CHUNK + l]
            nx0 = x0 + dt * x1
            nx1 = x1 + dt * (-p1 * x1 + p2 * x2 - p6)
            nx2 = x2 + dt * (-p3 * x1 - p4 * x2 + p5 * u)
            d00 = s01
            d01 = -p1 * s01 + p2 * s02 - x1
            d02 = -p3 * s01 - p4 * s02
            d10 = s11
            d11 = -p1 * s11 + p2 * s12 + x2
            d12 = -p3 * s11 - p4 * s12
            d20 = s21
            d21 = -p1 * s21 + p2 * s22
            d22 = -p3 * s21 - p4 * s22 - x1
            d30 = s31
            d31 = -p1 * s31 + p2 * s32
            d32 = -p3 * s31 - p4 * s32 - x2
            d40 = s41
            d41 = -p1 * s41 + p2 * s42
            d42 = -p3 * s41 - p4 * s42 + u
            d50 = s51
            d51 = -p1 * s51 + p2 * s52 - 1.0
            d52 = -p3 * s51 - p4 * s52
            s00 = s00 + dt * d00; s01 = s01 + dt * d01; s02 = s02 + dt * d02
            s10 = s10 + dt * d10; s11 = s11 + dt * d11; s12 = s12 + dt * d12
            s20 = s20 + dt * d20; s21 = s21 + dt * d21; s22 = s22 + dt * d22
            s30 = s30 + dt * d30; s31 = s31 + dt * d31; s32 = s32 + dt * d32
            s40 = s40 + dt * d40; s41 = s41 + dt * d41; s42 = s42 + dt * d42
            s50 = s50 + dt * d50; s51 = s51 + dt * d51; s52 = s52 + dt * d52
            e0 = m0 - nx0
            e1 = m1 - nx1
            e2 = m2 - nx2
            J1 = B[27 * CHUNK + l] + w * (e0 * e0 + e1 * e1 + e2 * e2)
            g0 = -2.0 * (s00 * e0 + s01 * e1 + s02 * e2)
            g1 = -2.0 * (s10 * e0 + s11 * e1 + s12 * e2)
            g2 = -2.0 * (s20 * e0 + s21 * e1 + s22 * e2)
            g3 = -2.0 * (s30 * e0 + s31 * e1 + s32 * e2)
            g4 = -2.0 * (s40 * e0 + s41 * e1 + s42 * e2)
            g5 = -2.0 * (s50 * e0 + s51 * e1 + s52 * e2)
            J2 = B[28 * CHUNK + l] + w * (g0 * g0 + g1 * g1 + g2 * g2 + g3 * g3 + g4 * g4 + g5 * g5)
            B[6 * CHUNK + l] = nx0; B[7 * CHUNK + l] = nx1; B[8 * CHUNK + l] = nx2
            B[9 * CHUNK + l] = s00; B[10 * CHUNK + l] = s01; B[11 * CHUNK + l] = s02
            B[12 * CHUNK + l] = s10; B[13 * CHUNK + l] = s11; B[14 * CHUNK + l] = s12
            B[15 * CHUNK + l] = s20; B[16 * CHUNK + l] = s21; B[17 * CHUNK + l] = s22
            B[18 * CHUNK + l] = s30; B[19 * CHUNK + l] = s31; B[20 * CHUNK + l] = s32
            B[21 * CHUNK + l] = s40; B[22 * CHUNK + l] = s41; B[23 * CHUNK + l] = s42
            B[24 * CHUNK + l] = s50; B[25 * CHUNK + l] = s51; B[26 * CHUNK + l] = s52
            B[27 * CHUNK + l] = J1; B[28 * CHUNK + l] = J2

@njit(**_JIT)
def window_constraints_chunk(B, nc, xc, x2_prev, p_true_c, p_prev, use_pprev, alpha, kp, kd, w_ref, sign, acc_mode,
                             dt, lower, upper, u_min, u_max, viol_measure, scale, u_over_window, xw, x2pw, ptw):
    """G (rows C_G..) and the violation (row C_V) of the nc (<= CHUNK) candidates of the chunk
    B whose p_bar and J1/J2 are in rows R_P.. and R_J..; the other arguments are
    :func:`evaluate_window_into`'s.

    Each candidate gets the candidate loop's operations in its order (control_u's expression, the
    NaN rules of control_range, the pairwise sum of the 14 magnitude terms), written as selects
    instead of branches so that the loops over the chunk vectorise: what a branch skips in the
    candidate loop is computed here and discarded, which changes no float that is kept."""
    inf = np.inf
    pp0 = p_prev[0]; pp1 = p_prev[1]; pp2 = p_prev[2]; pp3 = p_prev[3]; pp4 = p_prev[4]; pp5 = p_prev[5]
    for la in range(nc):
        a1 = B[(R_P + 0) * CHUNK + la]; a2 = B[(R_P + 1) * CHUNK + la]; a3 = B[(R_P + 2) * CHUNK + la]
        a4 = B[(R_P + 3) * CHUNK + la]; a5 = B[(R_P + 4) * CHUNK + la]; a6 = B[(R_P + 5) * CHUNK + la]
        if use_pprev:
            a1 = eq28_filter(alpha, a1, pp0)
            a2 = eq28_filter(alpha, a2, pp1)
            a3 = eq28_filter(alpha, a3, pp2)
            a4 = eq28_filter(alpha, a4, pp3)
            a5 = eq28_filter(alpha, a5, pp4)
            a6 = eq28_filter(alpha, a6, pp5)
        B[(C_Q + 0) * CHUNK + la] = a1; B[(C_Q + 1) * CHUNK + la] = a2; B[(C_Q + 2) * CHUNK + la] = a3
        B[(C_Q + 3) * CHUNK + la] = a4; B[(C_Q + 4) * CHUNK + la] = a5; B[(C_Q + 5) * CHUNK + la] = a6
    xs1 = xc[1]
    xs2 = xc[2]
    model = acc_mode == ACC_MODEL
    acc_c = 0.0
    if not model:
        acc_c = window_acceleration(acc_mode, xs1, xs2, x2_prev, p_true_c, dt)
    for lb in range(nc):
        b1 = B[(C_Q + 0) * CHUNK + lb]; b2 = B[(C_Q + 1) * CHUNK + lb]; b3 = B[(C_Q + 2) * CHUNK + lb]
        b4 = B[(C_Q + 3) * CHUNK + lb]; b5 = B[(C_Q + 4) * CHUNK + lb]; b6 = B[(C_Q + 5) * CHUNK + lb]
        acc_b = -b1 * xs1 + b2 * xs2 - b6 if model else acc_c
        u_b = control_with(b1, b2, b3, b4, b5, b6, xs1, xs2, acc_b, kp, kd, w_ref, sign)
        B[C_LO * CHUNK + lb] = u_b
        B[C_HI * CHUNK + lb] = u_b
    if u_over_window:
        for jw in range(xw.shape[0]):
            ws1 = xw[jw, 1]
            ws2 = xw[jw, 2]
            acc_w = 0.0
            if not model:
                acc_w = window_acceleration(acc_mode, ws1, ws2, x2pw[jw], ptw[jw], dt)
            for lc in range(nc):
                c1 = B[(C_Q + 0) * CHUNK + lc]; c2 = B[(C_Q + 1) * CHUNK + lc]
                c3 = B[(C_Q + 2) * CHUNK + lc]; c4 = B[(C_Q + 3) * CHUNK + lc]
                c5 = B[(C_Q + 4) * CHUNK + lc]; c6 = B[(C_Q + 5) * CHUNK + lc]
                acc_cl = -c1 * ws1 + c2 * ws2 - c6 if model else acc_w
                u_c = control_with(c1, c2, c3, c4, c5, c6, ws1, ws2, acc_cl, kp, kd, w_ref, sign)
                lo_c = B[C_LO * CHUNK + lc]
                hi_c = B[C_HI * CHUNK + lc]
                # the candidate loop's rule: a non-finite sample control makes both NaN, else
                # np.minimum / np.maximum, which keep a NaN already there
                finite_c = abs(u_c) < inf
                keep_lo = (lo_c != lo_c) | (lo_c < u_c)
                keep_hi = (hi_c != hi_c) | (hi_c > u_c)
                B[C_LO * CHUNK + lc] = (lo_c if keep_lo else u_c) if finite_c else np.nan
                B[C_HI * CHUNK + lc] = (hi_c if keep_hi else u_c) if finite_c else np.nan
    s0 = scale[0]; s1 = scale[1]; s2 = scale[2]; s3 = scale[3]; s4 = scale[4]; s5 = scale[5]; s6 = scale[6]
    s7 = scale[7]; s8 = scale[8]; s9 = scale[9]; s10 = scale[10]; s11 = scale[11]; s12 = scale[12]
    s13 = scale[13]
    lo0 = lower[0]; lo1 = lower[1]; lo2 = lower[2]; lo3 = lower[3]; lo4 = lower[4]; lo5 = lower[5]
    up0 = upper[0]; up1 = upper[1]; up2 = upper[2]; up3 = upper[3]; up4 = upper[4]; up5 = upper[5]
    count = viol_measure == VM_COUNT
    for l in range(nc):
        p1 = B[(R_P + 0) * CHUNK + l]; p2 = B[(R_P + 1) * CHUNK + l]; p3 = B[(R_P + 2) * CHUNK + l]
        p4 = B[(R_P + 3) * CHUNK + l]; p5 = B[(R_P + 4) * CHUNK + l]; p6 = B[(R_P + 5) * CHUNK + l]
        g0 = B[C_HI * CHUNK + l] - u_max
        g1 = u_min - B[C_LO * CHUNK + l]
        g2 = p1 - up0; g3 = p2 - up1; g4 = p3 - up2; g5 = p4 - up3; g6 = p5 - up4; g7 = p6 - up5
        g8 = lo0 - p1; g9 = lo1 - p2; g10 = lo2 - p3; g11 = lo3 - p4; g12 = lo4 - p5; g13 = lo5 - p6
        B[(C_G + 0) * CHUNK + l] = g0; B[(C_G + 1) * CHUNK + l] = g1
        B[(C_G + 2) * CHUNK + l] = g2; B[(C_G + 3) * CHUNK + l] = g3; B[(C_G + 4) * CHUNK + l] = g4
        B[(C_G + 5) * CHUNK + l] = g5; B[(C_G + 6) * CHUNK + l] = g6; B[(C_G + 7) * CHUNK + l] = g7
        B[(C_G + 8) * CHUNK + l] = g8; B[(C_G + 9) * CHUNK + l] = g9; B[(C_G + 10) * CHUNK + l] = g10
        B[(C_G + 11) * CHUNK + l] = g11; B[(C_G + 12) * CHUNK + l] = g12; B[(C_G + 13) * CHUNK + l] = g13
        # core.problem.violation: a non-finite J or G is maximally infeasible
        ok = (abs(B[R_J * CHUNK + l]) < inf) & (abs(B[(R_J + 1) * CHUNK + l]) < inf)
        ok = ok & (abs(g0) < inf) & (abs(g1) < inf) & (abs(g2) < inf) & (abs(g3) < inf) & (abs(g4) < inf)
        ok = ok & (abs(g5) < inf) & (abs(g6) < inf) & (abs(g7) < inf) & (abs(g8) < inf) & (abs(g9) < inf)
        ok = ok & (abs(g10) < inf) & (abs(g11) < inf) & (abs(g12) < inf) & (abs(g13) < inf)
        if count:
            # small integers: the order of the additions cannot change the sum
            any3 = (g2 > 0.0) | (g3 > 0.0) | (g4 > 0.0) | (g5 > 0.0) | (g6 > 0.0) | (g7 > 0.0)
            any4 = (g8 > 0.0) | (g9 > 0.0) | (g10 > 0.0) | (g11 > 0.0) | (g12 > 0.0) | (g13 > 0.0)
            v = ((1.0 if g0 > 0.0 else 0.0) + (1.0 if g1 > 0.0 else 0.0)) + ((1.0 if any3 else 0.0)
                                                                         + (1.0 if any4 else 0.0))
            B[C_V * CHUNK + l] = v if ok else 4.0
        else:
            # numpy's pairwise sum of the 14 terms, as in the candidate loop
            t0 = max(g0, 0.0) / s0; t1 = max(g1, 0.0) / s1; t2 = max(g2, 0.0) / s2; t3 = max(g3, 0.0) / s3
            t4 = max(g4, 0.0) / s4; t5 = max(g5, 0.0) / s5; t6 = max(g6, 0.0) / s6; t7 = max(g7, 0.0) / s7
            t8 = max(g8, 0.0) / s8; t9 = max(g9, 0.0) / s9; t10 = max(g10, 0.0) / s10
            t11 = max(g11, 0.0) / s11; t12 = max(g12, 0.0) / s12; t13 = max(g13, 0.0) / s13
            v = ((t0 + t1) + (t2 + t3)) + ((t4 + t5) + (t6 + t7))
            v += t8
            v += t9
            v += t10
            v += t11
            v += t12
            v += t13
            B[C_V * CHUNK + l] = v if ok else inf


@njit(inline="always", **_JIT)
def con_width(B):
    """Columns of G a whole run keeps for the SIMD buffer B: none in lockstep (size SIMD_BUFFER),
    where the constraints and the violation are computed in registers and only viol and feas are
    used (the G of the population was copied about, never read: ~10 % of an evaluation); all
    N_CON candidate by candidate (B empty), whose violation is computed from G."""
    return N_CON if B.shape[0] == 0 else 0


@njit(**_JIT)
def evaluate_window_simd(B, P, n_rows, x_start, u_win, x_meas, wq, dt, xc, x2_prev, p_true_c, p_prev,
                         use_pprev, alpha, kp, kd, w_ref, sign, acc_mode, lower, upper, u_min, u_max,
                         viol_measure, scale, u_over_window, xw, x2pw, ptw, J, G, viol, feas):
    """:func:`evaluate_window_into` (same arguments and outputs) in the buffer B (SIMD_BUFFER,),
    CHUNK candidates at a time: J1/J2 by :func:`window_objectives_chunk`, then G and the
    violation by :func:`window_constraints_chunk`. G (>= n_rows, N_CON or 0): with no columns it is
    not written (:func:`con_width`)."""
    n = u_win.shape[0]
    for c0 in range(0, n_rows, CHUNK):
        nc = min(CHUNK, n_rows - c0)
        for i in range(nc):
            for j in range(6):
                B[(R_P + j) * CHUNK + i] = P[c0 + i, j]
        window_objectives_chunk(B, nc, n, x_start, u_win, x_meas, wq, dt)
        window_constraints_chunk(B, nc, xc, x2_prev, p_true_c, p_prev, use_pprev, alpha, kp, kd, w_ref, sign,
                                 acc_mode, dt, lower, upper, u_min, u_max, viol_measure, scale, u_over_window,
                                 xw, x2pw, ptw)
        for i in range(nc):
            r = c0 + i
            J[r, 0] = B[R_J * CHUNK + i]
            J[r, 1] = B[(R_J + 1) * CHUNK + i]
            v = B[C_V * CHUNK + i]
            viol[r] = v
            feas[r] = v == 0.0
        if G.shape[1] > 0:  # whole runs pass G without columns (con_width): they use viol and feas only
            for c in range(N_CON):
                for i in range(nc):
                    G[c0 + i, c] = B[(C_G + c) * CHUNK + i]


@njit(**_JIT)
def evaluate_window_into(B, P, n_rows, x_start, u_win, x_meas, wq, dt, xc, x2_prev, p_true_c, p_prev,
                         use_pprev, alpha, kp, kd, w_ref, sign, acc_mode, lower, upper, u_min, u_max,
                         viol_measure, scale, u_over_window, xw, x2pw, ptw, J, G, viol, feas):
    """Objectives, constraints and violation of the first ``n_rows`` rows of ``P``.

    P: (>= n_rows, 6) candidates p_bar. Window data (Definition 2): x_start (3,) measured state at
    t_m, u_win (n,) recorded inputs, x_meas (n, 3) measured states t_m+dt..t_n, wq (n+1,) quadrature
    weights. Control context of g1/g2 (DC eq. 2): xc (3,) state u(t+dt) is computed from, x2_prev
    previous measured speed, p_true_c (6,) true p (acceleration "plant"), p_prev (6,) filter state
    (used when ``use_pprev``), alpha. scale (14,) magnitude divisors.
    u_over_window (``window.constraint_u_over == "window"``): g1/g2 also hold at every window
    sample, xw (m, 3) measured states, x2pw (m,) the speed one sample before each, ptw (m, 6) true
    p (``dc_window.control_range``); otherwise these are ignored (pass (0, .) arrays).
    Outputs (written in place): J (>= n_rows, 2) = [J1, J2] (DC eq. 3), G (>= n_rows, 14) = [g1, g2,
    g3 (6), g4 (6)] (DC eqs. 15-18), viol (>= n_rows,), feas (>= n_rows,) bool.

    The arithmetic copies the reference expression by expression (so G and the states are bit
    identical); only the sums over time steps in J1/J2 are accumulated sequentially, where the
    reference's einsum uses its own SIMD order: J1/J2 agree to ~1e-15 relative, not bit for bit.
    The k = 0 sample is skipped: e_bar(t_m) = 0 and s(t_m) = 0, so its term is exactly zero.

    B: the SIMD buffer. Empty (size 0): candidate by candidate, the loop below (today's engine,
    the baseline). Of size SIMD_BUFFER: CHUNK candidates in lockstep, objectives, constraints and
    violation (:func:`evaluate_window_simd`), the same operations in the same order per
    candidate, so the same floats (tests/kernels/test_dc_simd.py).
    """
    if B.shape[0] > 0:
        evaluate_window_simd(B, P, n_rows, x_start, u_win, x_meas, wq, dt, xc, x2_prev, p_true_c, p_prev,
                             use_pprev, alpha, kp, kd, w_ref, sign, acc_mode, lower, upper, u_min, u_max,
                             viol_measure, scale, u_over_window, xw, x2pw, ptw, J, G, viol, feas)
        return
    n = u_win.shape[0]
    t = np.empty(N_CON)  # magnitude terms, reused across rows
    for r in range(n_rows):
        p1 = P[r, 0]
        p2 = P[r, 1]
        p3 = P[r, 2]
        p4 = P[r, 3]
        p5 = P[r, 4]
        p6 = P[r, 5]
        # estimated model x_bar and sensitivities s^i_j (DC eqs. 7-12), zero initial conditions
        x0 = x_start[0]
        x1 = x_start[1]
        x2 = x_start[2]
        s00 = s01 = s02 = s10 = s11 = s12 = s20 = s21 = s22 = 0.0
        s30 = s31 = s32 = s40 = s41 = s42 = s50 = s51 = s52 = 0.0
        J1 = 0.0
        J2 = 0.0
        for k in range(n):
            u = u_win[k]
            nx0 = x0 + dt * x1
            nx1 = x1 + dt * (-p1 * x1 + p2 * x2 - p6)
            nx2 = x2 + dt * (-p3 * x1 - p4 * x2 + p5 * u)
            # ds = A s + df/dp; the extra df/dp terms are added after, as the reference does
            d00 = s01
            d01 = -p1 * s01 + p2 * s02 - x1        # DC eq. 7
            d02 = -p3 * s01 - p4 * s02
            d10 = s11
            d11 = -p1 * s11 + p2 * s12 + x2        # DC eq. 8
            d12 = -p3 * s11 - p4 * s12
            d20 = s21
            d21 = -p1 * s21 + p2 * s22
            d22 = -p3 * s21 - p4 * s22 - x1        # DC eq. 9
            d30 = s31
            d31 = -p1 * s31 + p2 * s32
            d32 = -p3 * s31 - p4 * s32 - x2        # DC eq. 10
            d40 = s41
            d41 = -p1 * s41 + p2 * s42
            d42 = -p3 * s41 - p4 * s42 + u         # DC eq. 11
            d50 = s51
            d51 = -p1 * s51 + p2 * s52 - 1.0       # DC eq. 12
            d52 = -p3 * s51 - p4 * s52
            s00 = s00 + dt * d00
            s01 = s01 + dt * d01
            s02 = s02 + dt * d02
            s10 = s10 + dt * d10
            s11 = s11 + dt * d11
            s12 = s12 + dt * d12
            s20 = s20 + dt * d20
            s21 = s21 + dt * d21
            s22 = s22 + dt * d22
            s30 = s30 + dt * d30
            s31 = s31 + dt * d31
            s32 = s32 + dt * d32
            s40 = s40 + dt * d40
            s41 = s41 + dt * d41
            s42 = s42 + dt * d42
            s50 = s50 + dt * d50
            s51 = s51 + dt * d51
            s52 = s52 + dt * d52
            x0 = nx0
            x1 = nx1
            x2 = nx2
            e0 = x_meas[k, 0] - x0
            e1 = x_meas[k, 1] - x1
            e2 = x_meas[k, 2] - x2
            w = wq[k + 1]
            J1 += w * (e0 * e0 + e1 * e1 + e2 * e2)
            g0 = -2.0 * (s00 * e0 + s01 * e1 + s02 * e2)   # DC eq. 4
            g1 = -2.0 * (s10 * e0 + s11 * e1 + s12 * e2)
            g2 = -2.0 * (s20 * e0 + s21 * e1 + s22 * e2)
            g3 = -2.0 * (s30 * e0 + s31 * e1 + s32 * e2)
            g4 = -2.0 * (s40 * e0 + s41 * e1 + s42 * e2)
            g5 = -2.0 * (s50 * e0 + s51 * e1 + s52 * e2)
            J2 += w * (g0 * g0 + g1 * g1 + g2 * g2 + g3 * g3 + g4 * g4 + g5 * g5)
        J[r, 0] = J1
        J[r, 1] = J2
        # g1/g2: the control this candidate would produce (DC eq. 2), after the DC eq. 28 filter
        if use_pprev:
            q1 = eq28_filter(alpha, p1, p_prev[0])
            q2 = eq28_filter(alpha, p2, p_prev[1])
            q3 = eq28_filter(alpha, p3, p_prev[2])
            q4 = eq28_filter(alpha, p4, p_prev[3])
            q5 = eq28_filter(alpha, p5, p_prev[4])
            q6 = eq28_filter(alpha, p6, p_prev[5])
        else:
            q1, q2, q3, q4, q5, q6 = p1, p2, p3, p4, p5, p6
        uc = control_u(q1, q2, q3, q4, q5, q6, xc[1], xc[2], x2_prev, p_true_c, acc_mode, dt, kp, kd, w_ref,
                       sign)
        u_lo = uc
        u_hi = uc
        if u_over_window:
            # control_range: np.minimum/np.maximum (NaN-propagating) over the samples, and a
            # non-finite sample control makes both NaN
            for jw in range(xw.shape[0]):
                uj = control_u(q1, q2, q3, q4, q5, q6, xw[jw, 1], xw[jw, 2], x2pw[jw], ptw[jw], acc_mode, dt,
                               kp, kd, w_ref, sign)
                if np.isfinite(uj):
                    if not (np.isnan(u_lo) or u_lo < uj):
                        u_lo = uj
                    if not (np.isnan(u_hi) or u_hi > uj):
                        u_hi = uj
                else:
                    u_lo = np.nan
                    u_hi = np.nan
        G[r, 0] = u_hi - u_max
        G[r, 1] = u_min - u_lo
        for j in range(D):
            G[r, 2 + j] = P[r, j] - upper[j]
            G[r, 8 + j] = lower[j] - P[r, j]
        # violation (core.problem.violation): non-finite J or G -> maximally infeasible
        bad = not (np.isfinite(J1) and np.isfinite(J[r, 1]))
        for c in range(N_CON):
            if not np.isfinite(G[r, c]):
                bad = True
        if viol_measure == VM_COUNT:
            if bad:
                v = 4.0
            else:
                v = 0.0
                if G[r, 0] > 0.0:
                    v += 1.0
                if G[r, 1] > 0.0:
                    v += 1.0
                for lo_c in (2, 8):
                    for c in range(lo_c, lo_c + 6):
                        if G[r, c] > 0.0:
                            v += 1.0
                            break
        else:
            if bad:
                v = np.inf
            else:
                # numpy's pairwise sum of 14 terms: 8 partial sums combined as a tree, then the
                # rest sequentially; copied so the magnitude is bit identical
                for c in range(N_CON):
                    t[c] = max(G[r, c], 0.0) / scale[c]
                v = ((t[0] + t[1]) + (t[2] + t[3])) + ((t[4] + t[5]) + (t[6] + t[7]))
                for c in range(8, N_CON):
                    v += t[c]
        viol[r] = v
        feas[r] = v == 0.0


@njit(**_JIT)
def evaluate_window(P, n_rows, x_start, u_win, x_meas, wq, dt, xc, x2_prev, p_true_c, p_prev, use_pprev,
                    alpha, kp, kd, w_ref, sign, acc_mode, lower, upper, u_min, u_max, viol_measure, scale,
                    u_over_window, xw, x2pw, ptw, J, G, viol, feas):
    """:func:`evaluate_window_into` candidate by candidate (the Exp 4 window problem's entry)."""
    evaluate_window_into(np.empty(0), P, n_rows, x_start, u_win, x_meas, wq, dt, xc, x2_prev, p_true_c, p_prev,
                         use_pprev, alpha, kp, kd, w_ref, sign, acc_mode, lower, upper, u_min, u_max,
                         viol_measure, scale, u_over_window, xw, x2pw, ptw, J, G, viol, feas)


# --- DE operators ------------------------------------------------------------------------

@njit(**_JIT)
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


@njit(**_JIT)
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


@njit(**_JIT)
def distinct_indices_pcg(st, n_pop, k, R):
    """``distinct_indices`` on the inline PCG64 stream, branch-free.

    Each uniform key is the 53-bit integer behind ``random()`` (the double is that integer times
    2^-53, so the two orders agree, ties included); packed with its column index as
    key * 1024 + j, one integer comparison orders by key and then by index, which is the stable
    argsort's order. The four smallest of a row are kept by min/max insertion; the diagonal gets
    the largest value so it is never kept. Needs n_pop <= 1024 (checked by the caller).
    """
    big = np.int64(0x7FFFFFFFFFFFFFFF)
    for i in range(n_pop):
        a0 = big
        a1 = big
        a2 = big
        a3 = big
        for j in range(n_pop):
            v = (np.int64(pcg_next64(st) >> np.uint64(11)) << 10) | j
            if j == i:
                v = big
            n3 = max(a2, min(a3, v))
            n2 = max(a1, min(a2, v))
            n1 = max(a0, min(a1, v))
            a0 = min(a0, v)
            a1 = n1
            a2 = n2
            a3 = n3
        R[i, 0] = a0 & 1023
        if k > 1:
            R[i, 1] = a1 & 1023
        if k > 2:
            R[i, 2] = a2 & 1023
        if k > 3:
            R[i, 3] = a3 & 1023


# --- the (NP, NP) uniform block, its draws computed in parallel ------------------------------
# PCG64's state is an LCG, s_{n+1} = M s_n + c (mod 2^128), so d steps at once are one affine map
# s_{n+d} = M^d s_n + c (M^{d-1} + ... + 1): ``pcg_jump``, O'Neill's advance by squaring. A row of
# the block is NP consecutive draws, so with every row's first state known (NP jumps of NP steps)
# the rows are independent LCG streams advanced in lockstep, column by column: a loop over rows
# that LLVM vectorises, where one serial 128-bit chain (~2.8 ns a draw here) could not be.
_M32 = np.uint64(0xFFFFFFFF)
_PCG_MUL_LO0 = np.uint64(int(_PCG_MUL_LO) & 0xFFFFFFFF)   # the 32-bit limbs of _PCG_MUL_LO: the
_PCG_MUL_LO1 = np.uint64(int(_PCG_MUL_LO) >> 32)          # high half of lo * _PCG_MUL_LO in lanes


@njit(**_JIT)
def pcg_jump(inc_hi, inc_lo, d):
    """(A_hi, A_lo, C_hi, C_lo): d steps of PCG64 with increment inc_hi:inc_lo are s -> A s + C
    (mod 2^128), A = M^d, C = inc (M^{d-1} + ... + 1); numpy's ``pcg_advance_lcg_128`` without
    applying it."""
    am_h, am_l = np.uint64(0), np.uint64(1)
    ac_h, ac_l = np.uint64(0), np.uint64(0)
    m_h, m_l = _PCG_MUL_HI, _PCG_MUL_LO
    c_h, c_l = inc_hi, inc_lo
    while d > 0:
        if d & 1:
            am_h, am_l = _mul128(am_h, am_l, m_h, m_l)
            th, tl = _mul128(ac_h, ac_l, m_h, m_l)
            ac_h, ac_l = _add128(th, tl, c_h, c_l)
        m1_h, m1_l = _add128(m_h, m_l, np.uint64(0), np.uint64(1))  # c <- (m + 1) c, m <- m^2: the map twice
        c_h, c_l = _mul128(m1_h, m1_l, c_h, c_l)
        m_h, m_l = _mul128(m_h, m_l, m_h, m_l)
        d >>= 1
    return am_h, am_l, ac_h, ac_l


@njit(**_JIT)
def distinct_indices_lanes(st, n_pop, k, R):
    """``distinct_indices_pcg`` with the rows of the (n_pop, n_pop) block drawn in lockstep.

    Row i's draws are state steps i n_pop + 1 .. (i + 1) n_pop of st, so lane i starts from the
    state i jumps of n_pop steps on (``pcg_jump``) and takes one plain PCG64 step per column j;
    the loop over lanes, innermost, is vectorised (4 lanes a ymm register with AVX-512 VL:
    vpmullq, vpmuludq for the high half, vprorvq for the output rotation, vpminuq / vpmaxuq).
    The lane count is rounded up to a multiple of 4, so no scalar remainder runs: the extra
    lanes draw past the block and are thrown away. Keys are unsigned, the 53 bits of ``random()``
    left in place with the column below them, (next64 & ~0x7FF) | j: one unsigned comparison
    orders by key, then index, the stable argsort's order (needs n_pop <= 2048); the diagonal is
    the largest value, never kept. Afterwards st is the state after the block's n_pop^2 draws
    (the last lane's), as if drawn one by one. R (n_pop, >= k) int64.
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
        th, tl = _mul128(jh, jl, h, l)
        h, l = _add128(th, tl, ch, cl)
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
            hi2, lo2 = _add128(mhi + lo * _PCG_MUL_HI + hi * _PCG_MUL_LO, nlo, inc_h, inc_l)
            L[i] = lo2
            H[i] = hi2
            v = (_xsl_rr(hi2, lo2) & np.uint64(0xFFFFFFFFFFFFF800)) | jj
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
    """The distinct indices of ``de_variants.distinct_indices`` by ``sampler`` (SAMPLER_*), for
    either stream. argsort: rows in lockstep on the inline PCG64 state (n_pop <= 2048), the
    reference loop otherwise; the same indices from the same stream consumption."""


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

    def impl_generator(g, n_pop, k, R, sampler):
        if sampler == SAMPLER_SEQUENTIAL:
            distinct_indices_sequential(g, n_pop, k, R)
        else:
            distinct_indices(g, n_pop, k, R)
    return impl_generator


@njit(**_JIT)
def binomial_mask(rng, n_pop, dim, CR, M):
    """M (n_pop, dim) bool: rand < CR or j = j_rand. Draws the uniforms first, then j_rand."""
    for i in range(n_pop):
        for j in range(dim):
            M[i, j] = draw_double(rng) < CR
    for i in range(n_pop):
        M[i, draw_index(rng, dim)] = True


@njit(**_JIT)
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


@njit(**_JIT)
def rank_before(p, q, feas, sec):
    """Member p precedes q in ``constrained_order``: feasible first, then ``sec``, then index."""
    if feas[p] != feas[q]:
        return feas[p]
    if nan_last_less(sec[p], sec[q]):
        return True
    if nan_last_less(sec[q], sec[p]):
        return False
    return p < q


@njit(**_JIT)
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


@njit(**_JIT)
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


@njit(**_JIT)
def crossover(M, V, X, U):
    """U = where(M, V, X), all (NP, 6)."""
    n_pop, dim = X.shape
    for i in range(n_pop):
        for j in range(dim):
            U[i, j] = V[i, j] if M[i, j] else X[i, j]


@njit(**_JIT)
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


# --- ranking, decision ------------------------------------------------------------------

@njit(**_JIT)
def lp_distance(J, idx, n_idx, w1, w2, eta, jmax0, jmax1, out):
    """DC eq. 27 with J* = 0 for rows ``idx[:n_idx]`` of J (N, 2): out[t] = L_p of J[idx[t]].

    An objective with zero range (J_max - J* = 0) contributes 0, as in the reference; the powers
    are ``np_scalar_power`` (``core.portable.power`` in the reference).
    """
    inv = 1.0 / eta
    for t in range(n_idx):
        r = idx[t]
        t0 = np.abs((J[r, 0] - 0.0) / jmax0) if jmax0 > 0 else 0.0
        t1 = np.abs((J[r, 1] - 0.0) / jmax1) if jmax1 > 0 else 0.0
        out[t] = np_scalar_power(np_scalar_power(w1 * t0, eta) + np_scalar_power(w2 * t1, eta), inv)


@njit(**_JIT)
def column_max(J, idx, n_idx, col):
    """max over rows idx[:n_idx] of J[:, col], NaN-propagating like ndarray.max."""
    m = J[idx[0], col]
    for t in range(1, n_idx):
        v = J[idx[t], col]
        if np.isnan(v) or v > m:
            m = v
            if np.isnan(v):
                break
    return m


@njit(**_JIT)
def feasible_indices(feas, n, idx):
    """Write the indices of the feasible rows among 0..n-1 into idx[:nf], in order; -> nf."""
    nf = 0
    for i in range(n):
        if feas[i]:
            idx[nf] = i
            nf += 1
    return nf


@njit(**_JIT)
def rank_secondary(J, viol, feas, n, mode, w1, w2, eta, sec):
    """sec (n,): the ``secondary`` key of ``constrained_order(pop, ranking_key(pop, mode))``.

    Feasible members: L_p normalised over the feasible members (mode lp) or J1 (mode j1);
    infeasible: the violation. Returns the index of x_best (position 0 of the order).
    """
    idx = np.empty(n, np.int64)
    nf = feasible_indices(feas, n, idx)
    for i in range(n):
        sec[i] = viol[i]
    if mode == RANK_J1:
        for t in range(nf):
            sec[idx[t]] = J[idx[t], 0]
    elif nf > 0:
        tmp = np.empty(nf)
        lp_distance(J, idx, nf, w1, w2, eta, column_max(J, idx, nf, 0), column_max(J, idx, nf, 1), tmp)
        for t in range(nf):
            sec[idx[t]] = tmp[t]
    best = 0
    for i in range(1, n):
        if rank_before(i, best, feas, sec):
            best = i
    return best


@njit(**_JIT)
def choose(J, viol, feas, n, rule, w1, w2, eta):
    """Index the decision maker picks among rows 0..n-1 (``decision.choose``, nadir = same set).

    No feasible member: least violation, ties by J1, then index. Otherwise the feasible member
    with the smallest L_p (J_max over the feasible members) or J1, ties to the lower index.
    """
    idx = np.empty(n, np.int64)
    nf = feasible_indices(feas, n, idx)
    if nf == 0:
        best = 0
        for i in range(1, n):
            if nan_last_less(viol[i], viol[best]) or (
                    not nan_last_less(viol[best], viol[i]) and nan_last_less(J[i, 0], J[best, 0])):
                best = i
        return best
    key = np.empty(nf)
    if rule == RULE_MIN_J1:
        for t in range(nf):
            key[t] = J[idx[t], 0]
    else:
        lp_distance(J, idx, nf, w1, w2, eta, column_max(J, idx, nf, 0), column_max(J, idx, nf, 1), key)
    bt = 0
    for t in range(1, nf):
        if nan_last_less(key[t], key[bt]):
            bt = t
    return idx[bt]


# --- selection, archive ------------------------------------------------------------------

@njit(**_JIT)
def child_survives(rng, pJ, pv, pf, cJ, cv, cf, tie_rule, survival, take):
    """take (NP,) bool: the child replaces its parent (Algorithm 2). One coin per pair is always
    drawn, in pair order, whatever the comparisons give, as in the reference."""
    n_pop = pJ.shape[0]
    for i in range(n_pop):
        # the comparisons draw nothing, so drawing pair i's coin here gives the reference's
        # stream (all NP coins first) without an array for them
        coin = draw_double(rng) <= 0.5
        if pf[i] and cf[i]:
            if survival == SURV_PARETO:
                c_dom = dominates2(cJ[i, 0], cJ[i, 1], pJ[i, 0], pJ[i, 1])
                p_dom = dominates2(pJ[i, 0], pJ[i, 1], cJ[i, 0], cJ[i, 1])
                if tie_rule == TIE_COIN:
                    tt = coin
                elif tie_rule == TIE_PARENT:
                    tt = False
                else:
                    tt = True
                take[i] = c_dom or ((not c_dom) and (not p_dom) and tt)
            else:
                take[i] = cJ[i, 0] <= pJ[i, 0]
        elif pf[i] or cf[i]:
            take[i] = cf[i]
        else:
            take[i] = not (pv[i] < cv[i])


@njit(**_JIT)
def merge(take, X, J, G, viol, feas, cX, cJ, cG, cv, cf):
    """Parent arrays (NP, .) become the next generation: child rows where ``take``."""
    # element by element: a row slice assignment costs more than copying its 22 floats
    for i in range(X.shape[0]):
        if take[i]:
            for j in range(X.shape[1]):
                X[i, j] = cX[i, j]
            J[i, 0] = cJ[i, 0]
            J[i, 1] = cJ[i, 1]
            for c in range(G.shape[1]):
                G[i, c] = cG[i, c]
            viol[i] = cv[i]
            feas[i] = cf[i]


@njit(**_JIT)
def rows_equal(A, i, B, j):
    for c in range(A.shape[1]):
        if A[i, c] != B[j, c]:
            return False
    return True


@njit(**_JIT)
def archive_update(aX, aJ, na, X, J, feas, n):
    """Feasible non-dominated members of archive[:na] U feasible rows of X[:n], deduplicated
    (:func:`archive_insert` of every feasible row)."""
    return archive_insert(aX, aJ, na, X, J, feas, feas, n)


@njit(**_JIT)
def archive_insert(aX, aJ, na, X, J, feas, sel, n):
    """Feasible non-dominated members of archive[:na] U the feasible rows of X[:n] where sel
    (n,) is True, deduplicated (``update_archive`` of the archive and those rows).

    aX (cap, 6), aJ (cap, 2): the archive (its members are feasible, mutually non-dominated and
    distinct, which every archive this loop produces is). Returns (aX, aJ, na), reallocated when
    the capacity is exceeded (the archive is uncapped, as in the reference).

    Same members in the same order as ``update_archive``: a candidate equal (==, as np.unique's
    field-wise comparison) to an earlier pool row is dropped even if that row is later removed;
    the others are inserted one by one, which gives the same set as the batch filter because
    dominance is a strict partial order.
    """
    na0 = na
    cand = np.empty(n, np.int64)
    nc = 0
    for r in range(n):
        if not (feas[r] and sel[r]):
            continue
        dup = False
        for q in range(na0):
            if rows_equal(aX, q, X, r):
                dup = True
                break
        if not dup:
            for t in range(nc):
                if rows_equal(X, cand[t], X, r):
                    dup = True
                    break
        if not dup:
            cand[nc] = r
            nc += 1
    if na + nc > aX.shape[0]:
        cap = max(na + nc, 2 * aX.shape[0])
        nX = np.empty((cap, aX.shape[1]))
        nJ = np.empty((cap, 2))
        nX[:na] = aX[:na]
        nJ[:na] = aJ[:na]
        aX, aJ = nX, nJ
    for t in range(nc):
        r = cand[t]
        c0 = J[r, 0]
        c1 = J[r, 1]
        dominated = False
        for q in range(na):
            if dominates2(aJ[q, 0], aJ[q, 1], c0, c1):
                dominated = True
                break
        if dominated:
            continue
        w = 0
        for q in range(na):
            if not dominates2(c0, c1, aJ[q, 0], aJ[q, 1]):
                if w != q:
                    copy_row(aX, w, aX, q)  # element by element: a row assignment builds views
                    aJ[w, 0] = aJ[q, 0]
                    aJ[w, 1] = aJ[q, 1]
                w += 1
        na = w
        copy_row(aX, na, X, r)
        aJ[na, 0] = c0
        aJ[na, 1] = c1
        na += 1
    return aX, aJ, na


@njit(**_JIT)
def front_mask(J, feas, n, mask):
    """mask (n,): feasible rows that no feasible row dominates (``online._front_of``)."""
    for i in range(n):
        mask[i] = feas[i]
    for i in range(n):
        if not feas[i]:
            continue
        for j in range(n):
            if feas[j] and dominates2(J[j, 0], J[j, 1], J[i, 0], J[i, 1]):
                mask[i] = False
                break


# --- NSGA-II and PSO of Exp 4 (``optimisers.nsga2``, ``optimisers.pso``) -----------------------
#
# The window's generations of the two algorithms, drawing from the inline PCG64 stream in the
# reference's order and shapes (permutations by numpy's shuffle, ``integers`` by Lemire, every
# block of uniforms row-major), with the reference's expressions element by element and numpy's
# own power loop where the reference calls np.power. Settings arrive as the float array mopt
# (``experiments.dc_motor_fast.encode_moo_options``).

ALGO_NSGA2, ALGO_PSO = range(2)                                         # dc_motor_fast.MOO_ALGORITHMS
M_ALGO, M_GMAX, M_ETA_C, M_P_C, M_P_VAR, M_ETA_M, M_P_M, M_CHI, M_PHI1, M_PHI2, M_VMAX, M_CAP = range(12)
# the readings of Exp 4 (nsga2 / pso params constraint_handling, form, w_start, w_end, topology,
# leader) and "best" for leader best (optimiser.ranking, decision.weights, decision.eta)
M_CH, M_FORM, M_W0, M_W1, M_TOPO, M_LEADER, M_RANKING, M_LPW1, M_LPW2, M_LPETA = range(12, 22)
N_MOPT = 22  # M_VMAX <= 0: no velocity limit (v_max null); M_CAP: the leader archive's cap
CH_CONSTRAINED_DOMINATION, CH_FEASIBILITY_RULES = range(2)              # selection.CONSTRAINT_HANDLING
FORM_CONSTRICTION, FORM_INERTIA = range(2)                              # pso.FORMS
TOPO_GLOBAL, TOPO_RING = range(2)                                       # pso.TOPOLOGIES
LEADER_ARCHIVE, LEADER_BEST = range(2)                                  # pso.LEADERS


@njit(**_JIT)
def copy_row(A, i, B, j):
    """A[i] = B[j] element by element (a row assignment would build two refcounted views)."""
    for c in range(A.shape[1]):
        A[i, c] = B[j, c]


@njit(**_JIT)
def np_clip(v, lo, hi):
    """np.clip of one element (NaN stays NaN)."""
    if v < lo:
        v = lo
    if v > hi:
        v = hi
    return v


@njit(**_JIT)
def np_maximum(a, b):
    """np.maximum of one element: NaN if a is NaN (b is never NaN here)."""
    return a if (a >= b or np.isnan(a)) else b


@njit(**_JIT)
def front_ranks(J, idx, m, rank, order, last):
    """rank[idx[t]], t < m: the non-dominated front of each row idx[:m] of J (., 2), 0 = not
    dominated (``pareto.nondominated_sort`` of J[idx[:m]]). Returns the number of fronts.
    order, last (>= m,) int64: scratch.

    The fronts are the unique layers of the dominance relation, so any exact method gives the
    reference's integers; two objectives allow a sort instead of Deb's m^2 comparisons. A row with
    a NaN objective compares False both ways, so it dominates nothing and nothing dominates it:
    front 0, left out of the rest. In lexicographic (J1, J2) order every dominator of a row comes
    before it and a front's members have non-increasing J2, so a row is dominated by some member
    of a front exactly when it is dominated by the front's latest member, which holds for the
    fronts before its own and no other (each member of a front is dominated from the one before):
    the row goes to the first front whose latest member does not dominate it (bisection).
    """
    n_fronts = 0
    k = 0
    for t in range(m):  # order <- the NaN-free rows in lexicographic order (insertion sort)
        q = idx[t]
        if np.isnan(J[q, 0]) or np.isnan(J[q, 1]):
            rank[q] = 0
            n_fronts = 1
            continue
        j = k
        while j > 0:
            p = order[j - 1]
            if J[q, 0] < J[p, 0] or (J[q, 0] == J[p, 0] and J[q, 1] < J[p, 1]):
                order[j] = p
                j -= 1
            else:
                break
        order[j] = q
        k += 1
    n_sorted = 0  # fronts of the sorted rows; last[f]: the latest member of front f
    for t in range(k):
        q = order[t]
        lo = 0
        hi = n_sorted
        while lo < hi:  # the first front whose latest member does not dominate q
            mid = (lo + hi) // 2
            if dominates2(J[last[mid], 0], J[last[mid], 1], J[q, 0], J[q, 1]):
                lo = mid + 1
            else:
                hi = mid
        last[lo] = q
        rank[q] = lo
        if lo == n_sorted:
            n_sorted += 1
    return max(n_fronts, n_sorted)


@njit(**_JIT)
def constrained_rank_into(J, viol, feas, n, rank, rk):
    """rank (n,): ``nsga2.constrained_rank`` of rows 0..n-1. Feasible rows: their non-dominated
    front; infeasible rows: after the last feasible front, one front per distinct violation
    (np.unique: ascending, NaN last and equal to NaN). rk: the ranking scratch of ``moo_workspace``."""
    idx, idx2, order, last = rk
    nf = 0
    ni = 0
    for i in range(n):
        if feas[i]:
            idx[nf] = i
            nf += 1
        else:
            idx2[ni] = i
            ni += 1
    n_fronts = 0
    if nf > 0:
        n_fronts = front_ranks(J, idx, nf, rank, order, last)
    for t in range(1, ni):  # insertion sort by violation; ties keep index order
        q = idx2[t]
        j = t
        while j > 0 and nan_last_less(viol[q], viol[idx2[j - 1]]):
            idx2[j] = idx2[j - 1]
            j -= 1
        idx2[j] = q
    dense = 0
    for t in range(ni):
        if t > 0:
            a = viol[idx2[t]]
            b = viol[idx2[t - 1]]
            if not (a == b or (np.isnan(a) and np.isnan(b))):
                dense += 1
        rank[idx2[t]] = n_fronts + dense


@njit(**_JIT)
def by_rank(rank, n, base, gstart):
    """base[:n]: rows 0..n-1 ordered by rank, index order within a rank (a stable counting sort);
    gstart[r]..gstart[r+1]: the positions of rank r. Ranks are < n. Returns the number of ranks."""
    n_r = 0
    for i in range(n):
        n_r = max(n_r, rank[i] + 1)
    for r in range(n_r + 1):
        gstart[r] = 0
    for i in range(n):
        gstart[rank[i] + 1] += 1
    for r in range(n_r):
        gstart[r + 1] += gstart[r]
    for i in range(n):  # gstart[r] is the next free slot of rank r, then restored below
        base[gstart[rank[i]]] = i
        gstart[rank[i]] += 1
    for r in range(n_r, 0, -1):
        gstart[r] = gstart[r - 1]
    gstart[0] = 0
    return n_r


@njit(**_JIT)
def crowding_into(J, rank, n, dist, cw):
    """dist (n,): ``nsga2.crowding_distance(J[:n], rank[:n])``.

    Non-finite objectives are replaced by their column's largest finite value (0 when there is
    none); per objective the members of each front are ordered by (value, index), the order of the
    reference's stable lexsort, the two extremes get +inf and the others (f_next - f_prev) / span
    (0 for a zero span), added objective after objective. cw: the crowding scratch of
    ``moo_workspace``."""
    Jf, base, order, gstart = cw[0], cw[1], cw[2], cw[3]
    for k in range(2):
        cmax = -np.inf
        for i in range(n):
            if np.isfinite(J[i, k]) and J[i, k] > cmax:
                cmax = J[i, k]
        repl = cmax if np.isfinite(cmax) else 0.0
        for i in range(n):
            Jf[i, k] = J[i, k] if np.isfinite(J[i, k]) else repl
    n_r = by_rank(rank, n, base, gstart)
    for i in range(n):
        dist[i] = 0.0
    for k in range(2):
        for r in range(n_r):
            s = gstart[r]
            e = gstart[r + 1]
            for t in range(s, e):  # insertion sort of the front by objective k, stable
                q = base[t]
                j = t
                while j > s and Jf[q, k] < Jf[order[j - 1], k]:
                    order[j] = order[j - 1]
                    j -= 1
                order[j] = q
            span = Jf[order[e - 1], k] - Jf[order[s], k]
            for t in range(s, e):
                if t == s or t == e - 1:
                    d = np.inf
                elif span > 0:
                    d = (Jf[order[t + 1], k] - Jf[order[t - 1], k]) / span
                else:
                    d = 0.0
                dist[order[t]] += d


@njit(**_JIT)
def crowding_finite(Jf, rank):
    """(N,) crowding distance of the rows of Jf (N, M = 2), all finite, within their front
    ``rank`` (N,) >= 0: :func:`crowding_into` with its own scratch (the per-objective loop of
    ``nsga2.crowding_distance`` for the Python-loop engine, ``moo_kernels``)."""
    if Jf.shape[1] != 2:
        raise ValueError("crowding_finite: two objectives")
    n = Jf.shape[0]
    n_r = 0
    for i in range(n):
        n_r = max(n_r, rank[i] + 1)
    m = max(n, n_r)
    dist = np.zeros(n)
    if n > 0:
        crowding_into(Jf, rank, n, dist, (np.empty((n, 2)), np.zeros(m, np.int64), np.zeros(m, np.int64),
                                          np.zeros(m + 1, np.int64)))
    return dist


@njit(**_JIT)
def nondominated_rank(J):
    """Front rank (N,) int64 of every row of J (N, M), 0 = non-dominated (Deb's fast sort).

    Dominance as ``pareto.dominates``: a <= b in every objective and a < b in one; a NaN
    compares False, exactly as in numpy. Fronts are peeled in the same way as the reference.
    """
    n, m = J.shape
    dom = np.zeros((n, n), np.bool_)
    counts = np.zeros(n, np.int64)
    for a in range(n):
        for b in range(n):
            le = True
            lt = False
            for k in range(m):
                if not (J[a, k] <= J[b, k]):
                    le = False
                    break
                if J[a, k] < J[b, k]:
                    lt = True
            if le and lt:
                dom[a, b] = True
                counts[b] += 1
    rank = np.full(n, -1, np.int64)
    cur = np.empty(n, np.int64)
    nc = 0
    for i in range(n):
        if counts[i] == 0:
            cur[nc] = i
            nc += 1
    r = 0
    while nc > 0:
        for t in range(nc):
            rank[cur[t]] = r
        for t in range(nc):
            a = cur[t]
            for b in range(n):
                if dom[a, b]:
                    counts[b] -= 1
        for t in range(nc):
            counts[cur[t]] = -1  # ranked: never 0 again
        nc = 0
        for i in range(n):
            if counts[i] == 0:
                cur[nc] = i
                nc += 1
        r += 1
    return rank


@njit(**_JIT)
def survivor_order(st, rank, crowd, n, key, order):
    """order[:n]: ``np.lexsort((rng.random(n), -crowd, rank))`` (rank ascending, crowding
    descending, then the n fresh uniforms key (n,), then index), drawing the n uniforms."""
    for i in range(n):
        key[i] = draw_double(st)
    for i in range(n):
        j = i
        while j > 0:
            q = order[j - 1]
            if rank[i] < rank[q]:
                before = True
            elif rank[i] > rank[q]:
                before = False
            elif nan_last_less(-crowd[i], -crowd[q]):
                before = True
            elif nan_last_less(-crowd[q], -crowd[i]):
                before = False
            else:
                before = key[i] < key[q]  # equal keys: the lower index first, as it already is
            if not before:
                break
            order[j] = q
            j -= 1
        order[j] = i


@njit(**_JIT)
def tournament_draws(st, n, n_winners, perm, coin):
    """The draws of a round of binary tournaments (``nsga2.tournament``): ceil(2 n_winners / n)
    permutations of 0..n-1, each drawn whole, then one coin per tournament."""
    n_perm = (2 * n_winners + n - 1) // n
    for p in range(n_perm):
        pcg_permutation(st, n, perm[p * n:(p + 1) * n])
    for i in range(n_winners):
        coin[i] = draw_double(st) < 0.5


@njit(**_JIT)
def tournament_into(st, rank, crowd, n, n_winners, perm, coin, winners):
    """winners[:n_winners]: ``nsga2.tournament`` on the members 0..n-1. Competitors are consecutive
    pairs of ceil(2 n_winners / n) concatenated permutations (each drawn whole), then one coin per
    tournament; lower rank wins, then larger crowding, then the coin. perm (>= that many n,) int64,
    coin (>= n_winners,) bool: scratch."""
    tournament_draws(st, n, n_winners, perm, coin)
    for i in range(n_winners):
        a = perm[2 * i]
        b = perm[2 * i + 1]
        a_wins = rank[a] < rank[b] or (rank[a] == rank[b] and (crowd[a] > crowd[b] or (
            crowd[a] == crowd[b] and coin[i])))
        winners[i] = a if a_wins else b


@njit(**_JIT)
def rules_tournament_into(st, J, viol, feas, n, n_winners, perm, coin, winners):
    """winners[:n_winners]: ``nsga2.rules_tournament`` on the members 0..n-1: the competitors and
    coins of :func:`tournament_into`, the winner by ``selection.feasibility_rules_wins``
    (feasible first, smaller violation, Pareto dominance, else the coin)."""
    tournament_draws(st, n, n_winners, perm, coin)
    for i in range(n_winners):
        a = perm[2 * i]
        b = perm[2 * i + 1]
        if feas[a] and feas[b]:
            a_dom = dominates2(J[a, 0], J[a, 1], J[b, 0], J[b, 1])
            b_dom = dominates2(J[b, 0], J[b, 1], J[a, 0], J[a, 1])
            a_wins = a_dom or ((not b_dom) and coin[i])
        elif feas[a] or feas[b]:
            a_wins = feas[a]
        else:
            a_wins = viol[a] < viol[b] or (viol[a] == viol[b] and coin[i])
        winners[i] = a if a_wins else b


@njit(**_JIT)
def sbx_into(st, X, parents, n_pairs, lower, upper, eta, p_c, p_var, C, vw):
    """C rows 2i, 2i+1 (i < n_pairs) <- the bounded SBX children of X[parents[2i]], X[parents[2i+1]]
    (``nsga2.sbx``; C (2 n_pairs, 6)). Draws pair (n_pairs), var, u, swap (n_pairs, 6 each) in this
    order; the powers of the crossed variables are :func:`power_into`'s. vw: the variation scratch
    of ``moo_workspace``."""
    flag, u, ent, a1, a2 = vw[0], vw[1], vw[2], vw[3], vw[4]
    n = n_pairs
    for i in range(n):
        flag[i * D] = draw_double(st) < p_c  # the pair's flag, kept in its row's first slot below
    for i in range(n):
        pair = flag[i * D]
        for j in range(D):
            # var & pair & ... ; the pair flag is read before its slot is overwritten
            flag[i * D + j] = (draw_double(st) < p_var) and pair
    for q in range(n * D):
        u[q] = draw_double(st)
    nc = 0
    for i in range(n):
        for j in range(D):
            swap = draw_double(st) < 0.5
            p1 = X[parents[2 * i], j]
            p2 = X[parents[2 * i + 1], j]
            C[2 * i, j] = p1
            C[2 * i + 1, j] = p2
            if flag[i * D + j] and np.abs(p1 - p2) > 1e-14 and upper[j] > lower[j]:
                y1 = min(p1, p2)
                y2 = max(p1, p2)
                delta = y2 - y1
                a1[2 * nc] = 1.0 + 2.0 * (y1 - lower[j]) / delta
                a1[2 * nc + 1] = 1.0 + 2.0 * (upper[j] - y2) / delta
                ent[nc] = (i * D + j) * 2 + (1 if swap else 0)
                nc += 1
    power_into(a1, -(eta + 1.0), a2, 2 * nc)  # beta ** -(eta + 1)
    for t in range(2 * nc):
        uu = u[ent[t // 2] // 2]
        alpha = 2.0 - a2[t]
        a1[t] = uu * alpha if uu <= 1.0 / alpha else 1.0 / np_maximum(2.0 - uu * alpha, 1e-300)
    power_into(a1, 1.0 / (eta + 1.0), a2, 2 * nc)  # beta_q
    for t in range(nc):
        q = ent[t] // 2
        i = q // D
        j = q % D
        p1 = C[2 * i, j]
        p2 = C[2 * i + 1, j]
        y1 = min(p1, p2)
        y2 = max(p1, p2)
        delta = y2 - y1
        c1 = np_clip(0.5 * ((y1 + y2) - a2[2 * t] * delta), lower[j], upper[j])
        c2 = np_clip(0.5 * ((y1 + y2) + a2[2 * t + 1] * delta), lower[j], upper[j])
        if ent[t] % 2 == 1:
            c1, c2 = c2, c1
        C[2 * i, j] = c1
        C[2 * i + 1, j] = c2


@njit(**_JIT)
def polynomial_mutation_into(st, C, n, lower, upper, eta, p_m, vw):
    """C[:n] (6 columns) <- ``nsga2.polynomial_mutation`` of C[:n], in place: draws mut, then u
    (n, 6 each); each mutated variable moves by Deb's bounded polynomial step, its two powers
    by :func:`power_into`, then is clipped to the box. vw: as :func:`sbx_into`."""
    flag, u, ent, a1, a2 = vw[0], vw[1], vw[2], vw[3], vw[4]
    for i in range(n):
        for j in range(D):
            flag[i * D + j] = draw_double(st) < p_m and upper[j] > lower[j]
    nm = 0
    for i in range(n):
        for j in range(D):
            uu = draw_double(st)
            if flag[i * D + j]:
                span = upper[j] - lower[j]
                u[nm] = uu
                if uu <= 0.5:
                    a1[nm] = np_maximum(1.0 - (C[i, j] - lower[j]) / span, 0.0)
                else:
                    a1[nm] = np_maximum(1.0 - (upper[j] - C[i, j]) / span, 0.0)
                ent[nm] = i * D + j
                nm += 1
    power_into(a1, eta + 1.0, a2, nm)
    for t in range(nm):
        uu = u[t]
        if uu <= 0.5:
            a1[t] = np_maximum(2.0 * uu + (1.0 - 2.0 * uu) * a2[t], 0.0)
        else:
            a1[t] = np_maximum(2.0 * (1.0 - uu) + 2.0 * (uu - 0.5) * a2[t], 0.0)
    power_into(a1, 1.0 / (eta + 1.0), a2, nm)
    for t in range(nm):
        i = ent[t] // D
        j = ent[t] % D
        dq = a2[t] - 1.0 if u[t] <= 0.5 else 1.0 - a2[t]
        span = upper[j] - lower[j]
        C[i, j] = np_clip(C[i, j] + dq * span, lower[j], upper[j])


@njit(**_JIT)
def rank_and_crowding_into(J, viol, feas, n, rank, crowd, ws):
    """``nsga2.rank_and_crowding`` of rows 0..n-1: rank (n,) int64, crowd (n,)."""
    constrained_rank_into(J, viol, feas, n, rank, ws[2])
    crowding_into(J, rank, n, crowd, ws[3])


@njit(**_JIT)
def nsga2_generation(st, W, pop, rank, crowd, ws, mopt):
    """One generation of ``nsga2.nsga2_optimise`` on the window W, pop (NP rows) and its rank and
    crowding replaced by the survivors': offspring (tournament, SBX, mutation), their evaluation,
    the (mu + lambda) survival of parents U children."""
    X, J, G, viol, feas = pop
    NP = X.shape[0]
    mX, mJ, mG, mv, mf, mrank, mcrowd, key, order = ws[0]
    cX, cJ, cG, cv, cf = ws[1]
    vw = ws[4]
    perm, coin, parents = ws[5]
    lower = W[W_LOWER]
    upper = W[W_UPPER]
    n_pairs = (NP + 1) // 2
    if mopt[M_CH] == CH_FEASIBILITY_RULES:
        rules_tournament_into(st, J, viol, feas, NP, 2 * n_pairs, perm, coin, parents)
    else:
        tournament_into(st, rank, crowd, NP, 2 * n_pairs, perm, coin, parents)
    sbx_into(st, X, parents, n_pairs, lower, upper, mopt[M_ETA_C], mopt[M_P_C], mopt[M_P_VAR], cX, vw)
    polynomial_mutation_into(st, cX, NP, lower, upper, mopt[M_ETA_M], mopt[M_P_M], vw)
    evaluate_rows(W, cX, NP, cJ, cG, cv, cf)
    for i in range(NP):  # Population.concat(pop, child)
        copy_row(mX, i, X, i)
        copy_row(mJ, i, J, i)
        copy_row(mG, i, G, i)
        mv[i] = viol[i]
        mf[i] = feas[i]
        copy_row(mX, NP + i, cX, i)
        copy_row(mJ, NP + i, cJ, i)
        copy_row(mG, NP + i, cG, i)
        mv[NP + i] = cv[i]
        mf[NP + i] = cf[i]
    rank_and_crowding_into(mJ, mv, mf, 2 * NP, mrank, mcrowd, ws)
    survivor_order(st, mrank, mcrowd, 2 * NP, key, order)
    for t in range(NP):
        q = order[t]
        copy_row(X, t, mX, q)
        copy_row(J, t, mJ, q)
        copy_row(G, t, mG, q)
        viol[t] = mv[q]
        feas[t] = mf[q]
        rank[t] = mrank[q]
        crowd[t] = mcrowd[q]


@njit(**_JIT)
def truncate_leaders(lX, lJ, nl, cap, lcrowd, zeros, cw):
    """``pso.truncate_by_crowding``: at most cap members of the leader archive lX[:nl], lJ[:nl],
    the cap largest crowding distances kept (stable: ties to the earlier member), in archive
    order. Returns the new nl."""
    if nl <= cap:
        return nl
    crowding_into(lJ, zeros, nl, lcrowd, cw)
    w = 0
    for q in range(nl):
        pos = 0  # q's place in argsort(-crowd, kind="stable")
        for q2 in range(nl):
            if nan_last_less(-lcrowd[q2], -lcrowd[q]) or (q2 < q and not nan_last_less(-lcrowd[q], -lcrowd[q2])):
                pos += 1
        if pos < cap:
            copy_row(lX, w, lX, q)
            lJ[w, 0] = lJ[q, 0]
            lJ[w, 1] = lJ[q, 1]
            w += 1
    return w


@njit(**_JIT)
def choose_leaders_into(st, lX, lJ, nl, pX, pv, NP, L, lcrowd, zeros, ab, coin, cw):
    """L (NP, 6) <- ``pso.choose_leaders``: per particle the winner of a binary tournament between
    two random leaders (larger crowding wins, then a coin), or, with no leader yet, between two
    random personal bests (smaller violation wins, then a coin). Draws a, b (integers) then the
    coins. ab (2 NP,) int64, coin (NP,) bool: scratch."""
    if nl > 0:
        crowding_into(lJ, zeros, nl, lcrowd, cw)
        for q in range(2 * NP):
            ab[q] = draw_index(st, nl)
    else:
        for q in range(2 * NP):
            ab[q] = draw_index(st, NP)
    for i in range(NP):
        coin[i] = draw_double(st) < 0.5
    for i in range(NP):
        a = ab[i]
        b = ab[NP + i]
        if nl > 0:
            win = a if (lcrowd[a] > lcrowd[b] or (lcrowd[a] == lcrowd[b] and coin[i])) else b
            copy_row(L, i, lX, win)
        else:
            win = a if (pv[a] < pv[b] or (pv[a] == pv[b] and coin[i])) else b
            copy_row(L, i, pX, win)


@njit(**_JIT)
def constrained_dominates2(J, viol, feas, a, b):
    """Member a constrained-dominates b (``pso.constrained_dominates``, Deb et al. 2002 Sec. V)."""
    if feas[a] and feas[b]:
        return dominates2(J[a, 0], J[a, 1], J[b, 0], J[b, 1])
    if feas[a] or feas[b]:
        return feas[a]
    return viol[a] < viol[b]


@njit(**_JIT)
def ring_leaders_into(st, pJ, pv, pf, NP, u, lidx):
    """lidx (NP,) <- ``pso.local_leaders``: one uniform per particle, then the pick-th of the
    personal bests of i-1, i, i+1 that no other of the three constrained-dominates."""
    for i in range(NP):
        u[i] = draw_double(st)
    for i in range(NP):
        nb0 = (i - 1) % NP
        nb2 = (i + 1) % NP
        m = 0
        keep0 = keep1 = keep2 = True
        for c in range(3):
            q = nb0 if c == 0 else (i if c == 1 else nb2)
            kept = True
            for o in range(3):
                r = nb0 if o == 0 else (i if o == 1 else nb2)
                if o != c and constrained_dominates2(pJ, pv, pf, r, q):
                    kept = False
            if c == 0:
                keep0 = kept
            elif c == 1:
                keep1 = kept
            else:
                keep2 = kept
            if kept:
                m += 1
        pick = np.int64(u[i] * m)
        t = 0
        for c in range(3):
            kept = keep0 if c == 0 else (keep1 if c == 1 else keep2)
            if kept:
                if t == pick:
                    lidx[i] = nb0 if c == 0 else (i if c == 1 else nb2)
                t += 1


@njit(**_JIT)
def best_leaders_into(pJ, pv, pf, NP, ring, ranking, w1, w2, eta, sec, lidx):
    """lidx (NP,) <- ``pso.best_leaders``: the personal best first in the constrained order of the
    ranking (:func:`rank_secondary`, :func:`rank_before`), of the swarm or of the ring i-1, i, i+1."""
    best = rank_secondary(pJ, pv, pf, NP, ranking, w1, w2, eta, sec)
    for i in range(NP):
        if ring:
            w = (i - 1) % NP
            for q in (i, (i + 1) % NP):
                if rank_before(q, w, pf, sec):
                    w = q
            lidx[i] = w
        else:
            lidx[i] = best


@njit(**_JIT)
def pso_generation(st, W, pop, swarm, leaders, nl, ws, mopt, g):
    """Generation g (0-based) of ``pso.pso_optimise`` on the window W: leaders (the topology and
    leader readings), the velocity update (constriction or inertia weight) and position update
    (velocity limit, absorbing walls), the swarm's evaluation into swarm = (X, V, J, G,
    violation, feasible), the personal-best update of pop (``better_by_feasibility`` and
    ``merge``), the leader archive (X, J) update and truncation. Returns (leaders, nl)."""
    pX, pJ, pG, pv, pf = pop
    X, V, sJ, sG, sv, sf = swarm
    lX, lJ = leaders
    NP = X.shape[0]
    L, r1, r2, lcrowd, zeros, ab, coin = ws[6]
    sec, u, lidx = ws[7]
    cw = ws[3]
    lower = W[W_LOWER]
    upper = W[W_UPPER]
    chi = mopt[M_CHI]
    phi1 = mopt[M_PHI1]
    phi2 = mopt[M_PHI2]
    v_max = mopt[M_VMAX]
    inertia = mopt[M_FORM] == FORM_INERTIA
    w = 0.0
    if inertia:
        g_max = int(mopt[M_GMAX])
        w = mopt[M_W0] if g_max == 1 else mopt[M_W0] + (mopt[M_W1] - mopt[M_W0]) * g / (g_max - 1)
    if mopt[M_LEADER] == LEADER_BEST or mopt[M_TOPO] == TOPO_RING:
        if mopt[M_LEADER] == LEADER_BEST:
            best_leaders_into(pJ, pv, pf, NP, mopt[M_TOPO] == TOPO_RING, int(mopt[M_RANKING]), mopt[M_LPW1],
                              mopt[M_LPW2], mopt[M_LPETA], sec, lidx)
        else:
            ring_leaders_into(st, pJ, pv, pf, NP, u, lidx)
        for i in range(NP):
            copy_row(L, i, pX, lidx[i])
    else:
        choose_leaders_into(st, lX, lJ, nl, pX, pv, NP, L, lcrowd, zeros, ab, coin, cw)
    for i in range(NP):
        for j in range(D):
            r1[i, j] = draw_double(st)
    for i in range(NP):
        for j in range(D):
            r2[i, j] = draw_double(st)
    for i in range(NP):
        for j in range(D):
            if inertia:
                v = w * V[i, j] + phi1 * r1[i, j] * (pX[i, j] - X[i, j]) + phi2 * r2[i, j] * (L[i, j] - X[i, j])
            else:
                v = chi * (V[i, j] + phi1 * r1[i, j] * (pX[i, j] - X[i, j]) + phi2 * r2[i, j] * (L[i, j] - X[i, j]))
            if v_max > 0:
                vlim = v_max * (upper[j] - lower[j])
                v = np_clip(v, -vlim, vlim)
            x = X[i, j] + v
            if x < lower[j] or x > upper[j]:  # absorbing walls
                v = 0.0
            X[i, j] = np_clip(x, lower[j], upper[j])
            V[i, j] = v
    evaluate_rows(W, X, NP, sJ, sG, sv, sf)
    for i in range(NP):
        coin[i] = draw_double(st) < 0.5
    for i in range(NP):
        if sf[i] and pf[i]:
            n_dom = dominates2(sJ[i, 0], sJ[i, 1], pJ[i, 0], pJ[i, 1])
            o_dom = dominates2(pJ[i, 0], pJ[i, 1], sJ[i, 0], sJ[i, 1])
            if mopt[M_CH] == CH_CONSTRAINED_DOMINATION:
                take = n_dom
            else:
                take = n_dom or ((not n_dom) and (not o_dom) and coin[i])
        elif sf[i] or pf[i]:
            take = sf[i]
        else:
            take = sv[i] < pv[i]
        if take:
            copy_row(pX, i, X, i)
            copy_row(pJ, i, sJ, i)
            copy_row(pG, i, sG, i)
            pv[i] = sv[i]
            pf[i] = sf[i]
    lX, lJ, nl = archive_update(lX, lJ, nl, X, sJ, sf, NP)
    nl = truncate_leaders(lX, lJ, nl, int(mopt[M_CAP]), lcrowd, zeros, cw)
    return (lX, lJ), nl


@njit(**_JIT)
def moo_workspace(NP, mopt, ncon=N_CON):
    """The scratch of :func:`moo_generations` for a population of NP, allocated once per run:
    (merged parents U children, children, ranking, crowding, variation, tournament, PSO, PSO's
    ring and best leaders). The
    crowding scratch also serves the PSO leader archive, at most NP + mopt[M_CAP] members."""
    N2 = 2 * NP
    NC = max(N2, NP + int(mopt[M_CAP]))
    merged = (np.empty((N2, D)), np.empty((N2, 2)), np.empty((N2, ncon)), np.empty(N2), np.empty(N2, np.bool_),
              np.zeros(N2, np.int64), np.zeros(N2), np.empty(N2), np.zeros(N2, np.int64))
    n_pairs = (NP + 1) // 2
    child = (np.empty((2 * n_pairs, D)), np.empty((NP, 2)), np.empty((NP, ncon)), np.empty(NP),
             np.empty(NP, np.bool_))
    rk = (np.zeros(N2, np.int64), np.zeros(N2, np.int64), np.zeros(N2, np.int64), np.zeros(N2, np.int64))
    cw = (np.empty((NC, 2)), np.zeros(NC, np.int64), np.zeros(NC, np.int64), np.zeros(NC + 1, np.int64))
    nv = 2 * n_pairs * D
    vw = (np.zeros(nv, np.bool_), np.empty(nv), np.zeros(nv, np.int64), np.empty(2 * nv), np.empty(2 * nv))
    n_perm = (2 * 2 * n_pairs + NP - 1) // NP
    tw = (np.zeros(n_perm * NP, np.int64), np.zeros(2 * n_pairs, np.bool_), np.zeros(2 * n_pairs, np.int64))
    pw = (np.empty((NP, D)), np.empty((NP, D)), np.empty((NP, D)), np.empty(NC), np.zeros(NC, np.int64),
          np.zeros(N2, np.int64), np.zeros(NP, np.bool_))
    lw = (np.zeros(NP), np.zeros(NP), np.zeros(NP, np.int64))  # PSO's ring / best leaders: sec, u, leader index
    return merged, child, rk, cw, vw, tw, pw, lw


@njit(**_JIT)
def moo_generations(st, W, pop, ws, aX, aJ, na, memory_on, mopt):
    """``nsga2.nsga2_optimise`` or ``pso.pso_optimise`` (mopt[M_ALGO]) from the evaluated
    population pop: G_max generations, the memory aX[:na], aJ[:na] updated after each (the
    survivors, or the swarm's positions). pop ends as the survivors, or the personal bests.
    Returns (aX, aJ, na, evaluations)."""
    X, J, G, viol, feas = pop
    NP = X.shape[0]
    g_max = int(mopt[M_GMAX])
    lower = W[W_LOWER]
    upper = W[W_UPPER]
    if mopt[M_ALGO] == ALGO_NSGA2:
        rank = np.zeros(NP, np.int64)
        crowd = np.zeros(NP)
        rank_and_crowding_into(J, viol, feas, NP, rank, crowd, ws)
        for _g in range(g_max):
            nsga2_generation(st, W, pop, rank, crowd, ws, mopt)
            if memory_on:
                aX, aJ, na = archive_update(aX, aJ, na, X, J, feas, NP)
        return aX, aJ, na, g_max * NP
    cap = int(mopt[M_CAP])
    cX, cJ, cG, cv, cf = ws[1]
    Xs = np.empty((NP, D))
    V = np.zeros((NP, D))
    for i in range(NP):
        for j in range(D):
            Xs[i, j] = np_clip(X[i, j], lower[j], upper[j])
    leaders = (np.empty((NP + cap, D)), np.empty((NP + cap, 2)))
    lX, lJ, nl = archive_update(leaders[0], leaders[1], np.int64(0), X, J, feas, NP)
    nl = truncate_leaders(lX, lJ, nl, cap, ws[6][3], ws[6][4], ws[3])
    leaders = (lX, lJ)
    swarm = (Xs, V, cJ, cG, cv, cf)
    for g in range(g_max):
        leaders, nl = pso_generation(st, W, pop, swarm, leaders, nl, ws, mopt, g)
        if memory_on:
            aX, aJ, na = archive_update(aX, aJ, na, Xs, cJ, cf, NP)
    return aX, aJ, na, g_max * NP


# --- the whole run: one helper per function of the numpy reference ---------------------------
#
# Tuples group what the reference keeps in one object, so the helpers' signatures read like the
# reference's: W the window problem (``DCWindowProblem``: WindowData + ControlContext), pop and
# child the populations (``Population``: X, J, G, violation, feasible), de the ``DESettings``,
# online the ``OnlineSettings``.
W_LOWER, W_UPPER = 16, 17  # positions of p_MIN, p_MAX in W (evaluate_window's lower, upper)

@njit(**_JIT)
def plant_step(x, k, u_plant, pk, dt):
    """x[k+1] (3,) from x[k] under u_plant and the true p pk (6,): one explicit Euler step of
    DC eq. 1 (``plants.dc_motor.euler_step``, Algorithm 1 line 3)."""
    xk = x[k]
    dx1 = -pk[0] * xk[1] + pk[1] * xk[2] - pk[5]
    dx2 = -pk[2] * xk[1] - pk[3] * xk[2] + pk[4] * u_plant
    x[k + 1, 0] = xk[0] + xk[1] * dt
    x[k + 1, 1] = xk[1] + dx1 * dt
    x[k + 1, 2] = xk[2] + dx2 * dt


@njit(**_JIT)
def window_problem(y, u, p_true, start, end, wq, dt, p_prev, use_pprev, alpha, kp, kd, w_ref, sign, acc_mode,
                   lower, upper, u_lo, u_hi, viol_measure, scale, u_over_window, B):
    """W: the window t_start..t_end as the tuple of ``evaluate_window``'s arguments
    (``dc_motor.closed_loop`` building WindowData, ControlContext and DCWindowProblem).

    y (n+1, 3) measured states, u (n+1,) inputs, p_true (n+1, 6); the control context is taken at
    t_end, and with ``u_over_window`` also at the samples t_start..t_end-1 (their previous speed
    clamped at sample 0, as the reference's ``np.maximum(..., 0)``).
    """
    if u_over_window:
        xw = y[start:end]
        ptw = p_true[start:end]
        x2pw = np.empty(end - start)
        for jw in range(start, end):
            x2pw[jw - start] = y[max(jw - 1, 0), 1]
    else:
        xw = y[0:0]
        ptw = p_true[0:0]
        x2pw = np.empty(0)
    return (y[start], u[start:end], y[start + 1:end + 1], wq, dt, y[end], y[end - 1, 1], p_true[end], p_prev,
            use_pprev, alpha, kp, kd, w_ref, sign, acc_mode, lower, upper, u_lo, u_hi, viol_measure, scale,
            u_over_window, xw, x2pw, ptw, B)


@njit(inline="always", **_JIT)
def evaluate_rows(W, P, n_rows, J, G, viol, feas):
    """``evaluate_population(problem, P[:n_rows])``: :func:`evaluate_window` on the window W."""
    if W[26].shape[0] > 0:
        # straight to the lockstep code: one call with 34 arguments less per evaluation
        evaluate_window_simd(W[26], P, n_rows, W[0], W[1], W[2], W[3], W[4], W[5], W[6], W[7], W[8], W[9], W[10],
                             W[11], W[12], W[13], W[14], W[15], W[16], W[17], W[18], W[19], W[20], W[21], W[22],
                             W[23], W[24], W[25], J, G, viol, feas)
        return
    evaluate_window_into(W[26], P, n_rows, W[0], W[1], W[2], W[3], W[4], W[5], W[6], W[7], W[8], W[9], W[10],
                         W[11], W[12], W[13], W[14], W[15], W[16], W[17], W[18], W[19], W[20], W[21], W[22],
                         W[23], W[24], W[25], J, G, viol, feas)


@njit(**_JIT)
def reevaluate_memory(W, aX, aJ, na):
    """The memory aX[:na] (6 columns), aJ[:na] (2) re-evaluated on the new window W, keeping
    its feasible non-dominated members in order (reading note 6; the first step of
    ``online.solve_window``: ``evaluate_population`` then ``_front_of``). Returns the new na."""
    mJ = np.empty((na, 2))
    mG = np.empty((na, con_width(W[26])))
    mv = np.empty(na)
    mf = np.empty(na, np.bool_)
    evaluate_rows(W, aX, na, mJ, mG, mv, mf)
    mmask = np.empty(na, np.bool_)
    front_mask(mJ, mf, na, mmask)
    w = 0
    for q in range(na):
        if mmask[q]:
            copy_row(aX, w, aX, q)
            copy_row(aJ, w, mJ, q)
            w += 1
    return w


@njit(**_JIT)
def lp_best_mask(aJ, na, n_keep, w1, w2, eta, keep):
    """keep (>= na,) bool: the n_keep members of aJ[:na] with the smallest L_p (DC eq. 27, nadir
    over the memory, stable: ties to the earlier member), as ``online._lp_best``."""
    allidx = np.arange(na)
    key = np.empty(na)
    lp_distance(aJ, allidx, na, w1, w2, eta, column_max(aJ, allidx, na, 0), column_max(aJ, allidx, na, 1), key)
    for q in range(na):
        rank = 0
        for q2 in range(na):
            if nan_last_less(key[q2], key[q]) or (q2 < q and not nan_last_less(key[q], key[q2])):
                rank += 1
        keep[q] = rank < n_keep


@njit(**_JIT)
def cap_memory(aX, aJ, na, cap, w1, w2, eta):
    """``memory.cap``: a memory aX[:na], aJ[:na] larger than cap keeps its cap L_p-best members
    in memory order (``online.solve_window``). Returns the new na."""
    if cap == 0 or na <= cap:
        return na
    keep = np.empty(na, np.bool_)
    lp_best_mask(aJ, na, cap, w1, w2, eta, keep)
    w = 0
    for q in range(na):
        if keep[q]:
            aX[w] = aX[q]
            aJ[w] = aJ[q]
            w += 1
    return w


@njit(**_JIT)
def induced_population(rng, X, aX, aJ, na, from_memory, previous, n_seed_max, lower, span, w1, w2, eta):
    """X (NP, 6) <- the induced initial population of ``online.solve_window``.

    from_memory: at most n_seed_max members of the memory aX[:na], the n_seed_max best by L_p
    (DC eq. 27, stable) kept in memory order when it holds more; otherwise previous (6,), the
    previous p_bar, unless it is empty (0,) (SEEDPREV_NONE). The remaining rows are uniform in the
    box lower + U(0, 1) span.
    """
    NP = X.shape[0]
    if from_memory:
        if na > n_seed_max:
            keep = np.empty(na, np.bool_)
            lp_best_mask(aJ, na, n_seed_max, w1, w2, eta, keep)
            ns = 0
            for q in range(na):
                if keep[q] and ns < NP:
                    X[ns] = aX[q]
                    ns += 1
        else:
            ns = min(na, NP)
            for q in range(ns):
                X[q] = aX[q]
    elif previous.shape[0] > 0:
        X[0] = previous
        ns = 1
    else:  # memory.seed_previous none: previous is (0,), nothing carries over
        ns = 0
    for i in range(ns, NP):
        for j in range(D):
            X[i, j] = lower[j] + draw_double(rng) * span[j]


@njit(**_JIT)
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


@njit(**_JIT)
def mde_generation(rng, W, pop, child, scratch, de, pareto):
    """One generation of ``mde.mde_optimise`` on the window W, pop updated in place: ranking,
    trial vectors, bound handling, evaluation, Algorithm 2's survival and the merge. pareto:
    the constrained ranks, crowding and their scratch, filled for rand/2/dir under
    ``optimiser.dir_order: pareto_crowding`` (``nsga2.rank_and_crowding`` of the population)."""
    X, J, G, viol, feas = pop
    cX, cJ, cG, cv, cf = child
    R, V, M, take, sec = scratch
    (G_max, need_order, ranking, n_idx, mut, cross, F, K, CR, bounds_mode, tie_rule, survival,
     w1, w2, eta, sampler, dmode) = de
    prank, pcrowd, rk, cw = pareto
    NP = X.shape[0]
    best = 0
    if need_order:
        best = rank_secondary(J, viol, feas, NP, ranking, w1, w2, eta, sec)
    if mut == MUT_RAND_2_DIR and dmode == DIR_PARETO_CROWDING:
        constrained_rank_into(J, viol, feas, NP, prank, rk)
        crowding_into(J, prank, NP, pcrowd, cw)
    trial_vectors(rng, mut, cross, n_idx, sampler, X, best, feas, sec, F, K, CR, R, V, M, cX, dmode, viol, J, prank,
                  pcrowd)
    repair(cX, W[W_LOWER], W[W_UPPER], bounds_mode, rng)
    evaluate_rows(W, cX, NP, cJ, cG, cv, cf)
    child_survives(rng, J, viol, feas, cJ, cv, cf, tie_rule, survival, take)
    merge(take, X, J, G, viol, feas, cX, cJ, cG, cv, cf)


@njit(**_JIT)
def decide(pop, aX, aJ, na, memory_on, set_archive, rule, w1, w2, eta, fmask):
    """The decision maker at the end of ``online.solve_window`` (``decision.choose``).

    Chooses from the memory aX[:na] (set_archive and a non-empty memory) or the population.
    Returns (chosen (6,), its J1, J2, its feasibility, front_X (m, 6), front_J (m, 2), the
    number of feasible members of the population): the front is the memory when it is in use,
    else the population's feasible non-dominated members (fmask (NP,) bool: scratch).
    """
    X, J, G, viol, feas = pop
    NP = X.shape[0]
    n_feas = 0
    for i in range(NP):
        if feas[i]:
            n_feas += 1
    use_archive = memory_on and na > 0
    if use_archive and set_archive:
        ones = np.ones(na, np.bool_)
        kc = choose(aJ, np.zeros(na), ones, na, rule, w1, w2, eta)
        chosen = aX[kc].copy()
        cj0, cj1 = aJ[kc, 0], aJ[kc, 1]
        c_feas = True
    else:
        kc = choose(J, viol, feas, NP, rule, w1, w2, eta)
        chosen = X[kc].copy()
        cj0, cj1 = J[kc, 0], J[kc, 1]
        c_feas = feas[kc]
    if use_archive:
        front_X = aX[:na].copy()
        front_J = aJ[:na].copy()
    else:
        front_mask(J, feas, NP, fmask)
        nfront = 0
        for i in range(NP):
            if fmask[i]:
                nfront += 1
        front_X = np.empty((nfront, D))
        front_J = np.empty((nfront, 2))
        t = 0
        for i in range(NP):
            if fmask[i]:
                front_X[t] = X[i]
                front_J[t] = J[i]
                t += 1
    return chosen, cj0, cj1, c_feas, front_X, front_J, n_feas


def optimiser_workspace(NP, opt, ncon):
    """The optimiser's scratch for a population of NP (ncon: the columns of G, :func:`con_width`):
    MDE's (children, scratch) when opt is the DE settings tuple, :func:`moo_workspace` when it is
    the NSGA-II / PSO settings array."""


@overload(optimiser_workspace)
def _optimiser_workspace(NP, opt, ncon):
    if isinstance(opt, types.Array):
        return lambda NP, opt, ncon: moo_workspace(NP, opt, ncon)

    def impl(NP, opt, ncon):
        child = (np.empty((NP, D)), np.empty((NP, 2)), np.empty((NP, ncon)), np.empty(NP), np.empty(NP, np.bool_))
        scratch = (np.zeros((NP, 4), np.int64), np.empty((NP, D)), np.empty((NP, D), np.bool_),
                   np.empty(NP, np.bool_), np.zeros(NP))
        # rand/2/dir's Pareto order (optimiser.dir_order: pareto_crowding): ranks, crowding, their scratch
        rk = (np.zeros(NP + 1, np.int64), np.zeros(NP + 1, np.int64), np.zeros(NP + 1, np.int64),
              np.zeros(NP + 1, np.int64))
        cw = (np.empty((NP, 2)), np.zeros(NP + 1, np.int64), np.zeros(NP + 1, np.int64), np.zeros(NP + 2, np.int64))
        pareto = (np.zeros(NP, np.int64), np.zeros(NP), rk, cw)
        return child, scratch, pareto
    return impl


def optimise_window(rng, W, pop, ws, aX, aJ, na, memory_on, changed_only, opt):
    """The optimiser's generations on the window W from the evaluated pop, the memory aX[:na],
    aJ[:na] updated after each (Algorithm 1 line 25); -> (aX, aJ, na, evaluations). Chosen when
    compiling, by the type of opt: the DE settings tuple (``mde.mde_optimise``) or the NSGA-II /
    PSO settings array (:func:`moo_generations`).

    changed_only (MDE): after a generation, only the rows that the merge replaced are offered to
    the memory. The same memory, in the same order, whenever every member's J is its J on this
    window (the memory re-evaluated, ``memory.reevaluate``): a row kept from the generation
    before was offered then, and whatever became of it (a duplicate, dominated, inserted and
    kept, or removed by a member that dominates it) makes it a duplicate of a member or
    dominated now, by transitivity of dominance; a row equal to it has its J and shares its fate.
    Without the re-evaluation a member's J can be stale and its X equal to a row's whose J
    differs, so every row is offered (the caller passes False)."""


@overload(optimise_window, inline="always")
def _optimise_window(rng, W, pop, ws, aX, aJ, na, memory_on, changed_only, opt):
    if isinstance(opt, types.Array):
        return lambda rng, W, pop, ws, aX, aJ, na, memory_on, changed_only, opt: moo_generations(
            rng, W, pop, ws, aX, aJ, na, memory_on, opt)

    # MDE's loop stays in the caller (inlined): every extra level of calls above evaluate_window
    # makes numba optimise that code once more on a cold cache
    def impl(rng, W, pop, ws, aX, aJ, na, memory_on, changed_only, opt):
        X, J, G, viol, feas = pop
        NP = X.shape[0]
        take = ws[1][3]   # the rows the generation's merge replaced
        for _g in range(opt[0]):
            mde_generation(rng, W, pop, ws[0], ws[1], opt, ws[2])
            if memory_on:
                if changed_only:
                    aX, aJ, na = archive_insert(aX, aJ, na, X, J, feas, take, NP)
                else:
                    aX, aJ, na = archive_update(aX, aJ, na, X, J, feas, NP)
        return aX, aJ, na, opt[0] * NP
    return impl


@njit(**_JIT)
def solve_window(rng, W, pop, ws, aX, aJ, na, have_memory, previous, span, online, opt):
    """``online.solve_window`` on the window W, with MDE (opt: the DE settings tuple) or NSGA-II /
    PSO (opt: their settings array mopt) as the optimiser.

    Memory re-evaluation (reading note 6), the induced initial population, its evaluation and
    the memory update, the optimiser's generations (:func:`optimise_window`; ws its scratch),
    :func:`decide`. aX, aJ, na: the memory (``have_memory``: the reference's ``memory is not
    None``); previous (6,): the previous p_bar that seeds the population without memory members;
    span (6,) p_MAX - p_MIN. The memory is capped (``memory.cap``, :func:`cap_memory`) before the
    decision.
    Returns (aX, aJ, na, have_memory, chosen, J1, J2, feasible, front_X, front_J, n_feasible,
    evaluations, n_start: the memory size the window started from, after re-evaluation, or
    the front's size without the memory).
    """
    NP, memory_on, reevaluate, n_seed_max, rule, set_archive, w1, w2, eta, cap, changed_only = online
    X, J, G, viol, feas = pop
    fmask = np.empty(NP, np.bool_)
    n_eval = 0
    if memory_on and have_memory and na > 0 and reevaluate:
        n_eval += na
        na = reevaluate_memory(W, aX, aJ, na)
    n_start = na if (memory_on and have_memory) else 0
    induced_population(rng, X, aX, aJ, na, memory_on and have_memory and na > 0, previous, n_seed_max,
                       W[W_LOWER], span, w1, w2, eta)
    evaluate_rows(W, X, NP, J, G, viol, feas)
    n_eval += NP
    if memory_on:
        if not have_memory:
            na = 0
        aX, aJ, na = archive_update(aX, aJ, na, X, J, feas, NP)
        have_memory = True
    aX, aJ, na, n_gen = optimise_window(rng, W, pop, ws, aX, aJ, na, memory_on, changed_only, opt)
    n_eval += n_gen
    if memory_on:
        na = cap_memory(aX, aJ, na, cap, w1, w2, eta)
    chosen, cj0, cj1, c_feas, front_X, front_J, n_feas = decide(pop, aX, aJ, na, memory_on, set_archive, rule,
                                                                w1, w2, eta, fmask)
    if not memory_on:
        n_start = front_X.shape[0]
    return aX, aJ, na, have_memory, chosen, cj0, cj1, c_feas, front_X, front_J, n_feas, n_eval, n_start


@njit(**_JIT)
def run_closed_loop(rng, iopt, fopt, x0, z, noise_std, p_true, lower, upper, wq, scale, simd):
    """Algorithm 1 with MDE-IIP-NDSM for one run (``dc_motor.closed_loop``, algorithm "mde").

    rng: the run's optimiser Generator (STREAM_OPTIMISER), or its PCG64 state array. iopt
    (N_IOPT,), fopt (N_FOPT,): option codes (see the I_* / F_* indices). x0 (3,) x(0); z (n+1, 3)
    standard normals of the noise stream, drawn by the caller in the reference's order; noise_std
    (3,); p_true (n+1, 6) true p(t_k) of Table 1; lower/upper (6,) p_MIN/p_MAX; wq (nw+1,)
    quadrature weights; scale (14,) magnitude divisors; simd: the population evaluated in lockstep.

    Returns x, y (n+1, 3), u (n+1,), p_applied, p_raw (n+1, 6), win (5, n - nw) rows J1, J2,
    n_front, n_feasible, chosen_feasible, front_X (m, 6), front_J (m, 2), n_eval, diverged, and
    fronts (sum of n_front, 2): every window's front (J1, J2), one after the other.
    """
    de = (iopt[I_GMAX], iopt[I_NEED_ORDER] != 0, iopt[I_RANKING], iopt[I_NIDX], iopt[I_MUT], iopt[I_CROSS],
          fopt[F_F], fopt[F_K], fopt[F_CR], iopt[I_BOUNDS], iopt[I_TIE], iopt[I_SURVIVAL], fopt[F_W1], fopt[F_W2],
          fopt[F_ETA], iopt[I_SAMPLER], iopt[I_DIRORDER])
    return closed_loop(rng, iopt, fopt, x0, z, noise_std, p_true, lower, upper, wq, scale, simd, de)


@njit(**_JIT)
def run_closed_loop_moo(st, iopt, fopt, mopt, x0, z, noise_std, p_true, lower, upper, wq, scale):
    """Algorithm 1 with NSGA-II or PSO (mopt[M_ALGO]) for one run (``dc_motor.closed_loop``,
    algorithms "nsga2" and "pso", Exp 4): the whole on-line loop in one call.

    st: the run's optimiser stream as a PCG64 state array (``pcg_state``); mopt (N_MOPT,): the
    algorithm's settings (``dc_motor_fast.encode_moo_options``). The other arguments and the
    returned tuple are :func:`run_closed_loop`'s (the DE slots of iopt/fopt are unused); the population is
    evaluated in lockstep.
    """
    return closed_loop(st, iopt, fopt, x0, z, noise_std, p_true, lower, upper, wq, scale, True, mopt)


@njit(**_JIT)
def closed_loop(rng, iopt, fopt, x0, z, noise_std, p_true, lower, upper, wq, scale, simd, opt):
    """The loop of Algorithm 1 behind :func:`run_closed_loop` (opt: the DE settings tuple) and
    :func:`run_closed_loop_moo` (opt: mopt): plant, measurement, window problem,
    :func:`solve_window`, filter (DC eq. 28) and control (DC eq. 2), step by step."""
    NP = iopt[I_NP]
    nw = iopt[I_NW]
    n = iopt[I_N]
    timing_current = iopt[I_TIMING] == TIMING_CURRENT
    acc_mode = iopt[I_ACC]
    clip_u = iopt[I_CLIPU] != 0
    constraint_applied = iopt[I_CONSTRAINT_U] == CU_APPLIED
    viol_measure = iopt[I_VIOL]
    memory_on = iopt[I_MEM] != 0
    seed_prev = iopt[I_SEEDPREV]
    no_previous = np.empty(0)
    fkind = iopt[I_FILTER]
    filter_started = iopt[I_FINIT] == FINIT_ZERO
    u_over_window = iopt[I_UOVER] == UOVER_WINDOW
    dt = fopt[F_DT]
    u_init = fopt[F_UINIT]
    kp = fopt[F_KP]
    kd = fopt[F_KD]
    w_ref = fopt[F_WREF]
    sign = fopt[F_SIGN]
    u_lo = fopt[F_UMIN]
    u_hi = fopt[F_UMAX]
    w1 = fopt[F_W1]
    w2 = fopt[F_W2]
    eta = fopt[F_ETA]
    alpha = fopt[F_ALPHA]
    diverge_abs = fopt[F_DIVERGE]
    # the baseline engine (simd False) keeps offering every row to the memory
    online = (NP, memory_on, iopt[I_REEVAL] != 0, iopt[I_NSEEDMAX], iopt[I_RULE], iopt[I_SET] == SET_ARCHIVE,
              w1, w2, eta, iopt[I_CAP], simd and iopt[I_REEVAL] != 0)
    nds_at_start = iopt[I_NDSCOUNT] == NDSCOUNT_START

    x = np.full((n + 1, 3), np.nan)
    y = np.full((n + 1, 3), np.nan)
    u = np.full(n + 1, np.nan)
    p_applied = np.zeros((n + 1, 6))
    p_raw = np.zeros((n + 1, 6))
    n_win = max(n - nw, 0)
    win = np.full((5, n_win), np.nan)
    x[0] = x0
    y[0] = x[0] + noise_std * z[0]
    u[0] = u_init

    # population and the optimiser's scratch buffers, allocated once per run
    B = np.empty(SIMD_BUFFER if simd else 0)
    ncon = con_width(B)
    pop = (np.empty((NP, D)), np.empty((NP, 2)), np.empty((NP, ncon)), np.empty(NP), np.empty(NP, np.bool_))
    ws = optimiser_workspace(NP, opt, ncon)
    span = upper - lower
    aX = np.empty((4 * NP, D))
    aJ = np.empty((4 * NP, 2))
    # typed int64/bool from the start: a literal 0 / False here would make numba compile
    # solve_window and everything below it twice, once for the literal and once for the variable
    na = np.int64(0)
    have_memory = np.bool_(False)   # the reference's ``memory is not None``
    front_X = np.empty((0, D))
    front_J = np.empty((0, 2))
    # every window's front, back to back; 4 NP rows per window is a first guess (grown below)
    fronts = np.empty((n_win * 4 * NP, 2))
    nf = 0
    n_eval = 0
    diverged = False
    p_prev = np.zeros(6)

    for k in range(n):
        u_plant = u[k]
        if clip_u:
            u_plant = min(max(u_plant, u_lo), u_hi)
        plant_step(x, k, u_plant, p_true[k], dt)
        for j in range(3):
            y[k + 1, j] = x[k + 1, j] + noise_std[j] * z[k + 1, j]
        err = w_ref - x[k + 1, 1]
        finite = np.isfinite(x[k + 1, 0]) and np.isfinite(x[k + 1, 1]) and np.isfinite(x[k + 1, 2])
        if not (finite and abs(err) <= diverge_abs):
            diverged = True
            break
        if k < nw:
            u[k + 1] = u_init
            continue
        end = k + 1 if timing_current else k
        start = end - nw
        prev_applied = p_applied[k]
        prev_raw = p_raw[k]
        use_filter = fkind != FILT_NONE and filter_started
        if use_filter:
            filter_state(fkind, prev_applied, prev_raw, p_prev)
        W = window_problem(y, u, p_true, start, end, wq, dt, p_prev, use_filter and constraint_applied, alpha, kp,
                           kd, w_ref, sign, acc_mode, lower, upper, u_lo, u_hi, viol_measure, scale,
                           u_over_window, B)
        if seed_prev == SEEDPREV_FILTERED:
            previous = prev_applied
        elif seed_prev == SEEDPREV_RAW:
            previous = prev_raw
        else:
            previous = no_previous
        aX, aJ, na, have_memory, chosen, cj0, cj1, c_feas, front_X, front_J, n_feas, n_eval_w, n_start = \
            solve_window(rng, W, pop, ws, aX, aJ, na, have_memory, previous, span, online, opt)
        n_eval += n_eval_w

        iw = k - nw
        win[0, iw] = cj0
        win[1, iw] = cj1
        win[2, iw] = n_start if nds_at_start else front_X.shape[0]
        m = front_J.shape[0]
        if nf + m > fronts.shape[0]:
            # the memory is unbounded without a cap, so a front can outgrow the 4 NP guess:
            # grow geometrically (amortised O(1) per row) rather than fail
            grown = np.empty((max(2 * fronts.shape[0], nf + m), 2))
            grown[:nf] = fronts[:nf]
            fronts = grown
        fronts[nf:nf + m] = front_J
        nf += m
        win[3, iw] = n_feas
        win[4, iw] = 1.0 if c_feas else 0.0
        p_raw[k + 1] = chosen
        if use_filter:
            for j in range(6):
                p_applied[k + 1, j] = eq28_filter(alpha, chosen[j], p_prev[j])
        else:
            p_applied[k + 1] = chosen
        filter_started = True

        # the control actually applied, DC eq. 2 with p_applied
        pa = p_applied[k + 1]
        yc = y[end]
        u[k + 1] = control_u(pa[0], pa[1], pa[2], pa[3], pa[4], pa[5], yc[1], yc[2], y[end - 1, 1], p_true[end],
                             acc_mode, dt, kp, kd, w_ref, sign)
        if not np.isfinite(u[k + 1]):
            diverged = True
            break
    return x, y, u, p_applied, p_raw, win, front_X, front_J, n_eval, diverged, fronts[:nf].copy()
