"""numba kernels of the DC-motor on-line tuning loop (Algorithm 1 around MDE-IIP-NDSM, and around
NSGA-II or PSO for Exp 4), one module per job; imports between them point one way, down this list:

==============  =====================================================================================
module          job
==============  =====================================================================================
``codes``       the option codes (the slots of iopt / fopt / mopt, a string option as its position)
``rng``         numpy's PCG64 and Generator draws, inline on a (6,) state array
``scalar``      numpy's powers without its CPU-dispatched loop; NaN order, dominance, clip
``control``     the plant (DC eq. 1), the control (DC eq. 2), the filter (DC eq. 28)
``window``      the window problem: J1, J2, g1-g4 and the violation, per candidate and in lockstep
``de``          DE's distinct indices, the nine variants of DC eq. 26, bound handling
``selection``   ranking, the decision (DC eq. 27), Algorithm 2's selection, the external memory
``nsga2``       NSGA-II of Exp 4
``pso``         the PSO of Exp 4
``online``      one window of the on-line loop (``families.dc_motor.online.solve_window``)
``loop``        the whole run (``families.dc_motor.loop.closed_loop``)
==============  =====================================================================================

Each kernel mirrors a numpy reference function and the whole run is composed of them the way the
reference is; ``motorde.kernels.twins`` lists every kernel with its reference and its test.

Randomness: the kernels draw in exactly the order and shape the numpy reference does, so the
random stream is the same number for number; only floating-point summation order differs (see
``window.evaluate_window``). They draw from a copy of the run's PCG64 state
(``rng.pcg_state``, ``set_pcg_state``), on which ``draw_double`` / ``draw_index`` /
``de.draw_distinct`` compute numpy's numbers inline.

This package re-exports every module's public names, so callers write ``from motorde.kernels
import dc as K`` and ``K.run_closed_loop``.
"""
from __future__ import annotations

from motorde.kernels.dc.codes import (ACC_DIFFERENCE, ACC_MODEL, ACC_PLANT, ALGO_NSGA2, ALGO_PSO, BH_CLIP,
    BH_CONSTRAINT, BH_REFLECT, BH_RESAMPLE, CH_CONSTRAINED_DOMINATION, CH_FEASIBILITY_RULES, CROSS_BIN, CROSS_EXP,
    CROSS_NONE, CU_APPLIED, CU_RAW, D, DIR_DRAW, DIR_FEASIBILITY_RULES, DIR_PARETO_CROWDING, DIR_RANKING, FILT_EMA,
    FILT_NONE, FILT_TWO_TAP, FINIT_FIRST, FINIT_ZERO, FORM_CONSTRICTION, FORM_INERTIA, F_ALPHA, F_CR, F_DIVERGE,
    F_DT, F_ETA, F_F, F_K, F_KD, F_KP, F_SIGN, F_UINIT, F_UMAX, F_UMIN, F_W1, F_W2, F_WREF, I_ACC, I_BOUNDS, I_CAP,
    I_CLIPU, I_CONSTRAINT_U, I_CROSS, I_DIRORDER, I_FILTER, I_FINIT, I_GMAX, I_MEM, I_MUT, I_N, I_NDSCOUNT,
    I_NEED_ORDER, I_NIDX, I_NP, I_NSEEDMAX, I_NW, I_RANKING, I_REEVAL, I_RULE, I_SAMPLER, I_SEEDPREV, I_SET,
    I_SURVIVAL, I_TIE, I_TIMING, I_UOVER, I_VIOL, LEADER_ARCHIVE, LEADER_BEST, MUT_BEST_1, MUT_CURRENT_TO_BEST_1,
    MUT_CURRENT_TO_RAND_1, MUT_RAND_1, MUT_RAND_2_DIR, M_ALGO, M_CAP, M_CH, M_CHI, M_ETA_C, M_ETA_M, M_FORM, M_GMAX,
    M_LEADER, M_LPETA, M_LPW1, M_LPW2, M_PHI1, M_PHI2, M_P_C, M_P_M, M_P_VAR, M_RANKING, M_TOPO, M_VMAX, M_W0, M_W1,
    NDSCOUNT_END, NDSCOUNT_START, N_CON, N_FOPT, N_IOPT, N_MOPT, RANK_J1, RANK_LP, RULE_LP, RULE_MIN_J1,
    SAMPLER_ARGSORT, SAMPLER_SEQUENTIAL, SEEDPREV_FILTERED, SEEDPREV_NONE, SEEDPREV_RAW, SET_ARCHIVE, SET_POPULATION,
    SURV_J1, SURV_PARETO, TIE_CHILD, TIE_COIN, TIE_PARENT, TIMING_CURRENT, TIMING_DELAYED, TOPO_GLOBAL, TOPO_RING,
    UOVER_NEXT, UOVER_WINDOW, VM_COUNT, VM_MAGNITUDE)
from motorde.kernels.dc.rng import (PCG_MUL_HI, PCG_MUL_LO, add128, draw_double, draw_index, mul128, pcg_interval,
    pcg_jump, pcg_next32, pcg_next64, pcg_permutation, pcg_state, set_pcg_state, xsl_rr)
from motorde.kernels.dc.scalar import (copy_row, dominates2, nan_last_less, np_clip, np_maximum, np_scalar_power,
    power_into)
from motorde.kernels.dc.control import (control_u, control_with, eq28_filter, filter_state, plant_step,
    window_acceleration)
from motorde.kernels.dc.window import (CHUNK, C_G, C_HI, C_LO, C_Q, C_ROWS, C_V, G_KEPT, R_J, R_P, R_S, R_X,
    SIMD_BUFFER, W_LOWER, W_UPPER, evaluate_rows, evaluate_window, evaluate_window_simd, window_constraints_chunk,
    window_objectives_chunk, window_problem)
from motorde.kernels.dc.de import (binomial_mask, crossover, dir_before, distinct_indices, distinct_indices_lanes,
    distinct_indices_sequential, draw_distinct, exponential_mask, mutate, rank_before, repair, trial_vectors)
from motorde.kernels.dc.selection import (archive_insert, archive_update, child_survives, choose, column_max,
    feasible_indices, front_mask, lp_distance, merge, rank_secondary, rows_equal)
from motorde.kernels.dc.nsga2 import (by_rank, constrained_rank_into, crowding_finite, crowding_into, front_ranks,
    nondominated_rank, nsga2_generation, polynomial_mutation_into, rank_and_crowding_into, rules_tournament_into,
    sbx_into, survivor_order, tournament_draws, tournament_into)
from motorde.kernels.dc.pso import (best_leaders_into, choose_leaders_into, constrained_dominates2, pso_generation,
    ring_leaders_into, truncate_leaders)
from motorde.kernels.dc.online import (DESettings, OnlineSettings, cap_memory, decide, induced_population,
    lp_best_mask, mde_generation, moo_generations, moo_workspace, optimise_window, optimiser_workspace,
    reevaluate_memory, solve_window)
from motorde.kernels.dc.loop import (closed_loop, run_closed_loop, run_closed_loop_moo)
