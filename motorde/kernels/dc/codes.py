"""The option codes of the DC-motor kernels: every integer and float slot of the settings arrays
(``iopt``, ``fopt``, NSGA-II / PSO's ``mopt``) and every string option as its position in its option
list. The lists are defined once outside this package: ``families.dc_motor.fast.KERNEL_CODED`` (and
``VARIANT_CODED``, ``MOO_CODED``) names each list and the constant prefix here, and
tests/families/dc_motor/test_dc_option_codes.py checks that every constant equals the position of
its value and that every value has one.

``JIT``: the options of every kernel. ``error_model="numpy"``: a zero pb2*pb5 must give +-inf/NaN
(an infeasible candidate, as in the reference) rather than raise ZeroDivisionError; ``cache=True``
keeps the machine code on disk, keyed on all the package's sources (``motorde.kernels.cache``).
"""
from __future__ import annotations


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

JIT = dict(cache=True, error_model="numpy")


ALGO_NSGA2, ALGO_PSO = range(2)                                         # fast.MOO_ALGORITHMS
M_ALGO, M_GMAX, M_ETA_C, M_P_C, M_P_VAR, M_ETA_M, M_P_M, M_CHI, M_PHI1, M_PHI2, M_VMAX, M_CAP = range(12)
# the readings of Exp 4 (nsga2 / pso params constraint_handling, form, w_start, w_end, topology,
# leader) and "best" for leader best (optimiser.ranking, decision.weights, decision.eta)
M_CH, M_FORM, M_W0, M_W1, M_TOPO, M_LEADER, M_RANKING, M_LPW1, M_LPW2, M_LPETA = range(12, 22)
N_MOPT = 22  # M_VMAX <= 0: no velocity limit (v_max null); M_CAP: the leader archive's cap
CH_CONSTRAINED_DOMINATION, CH_FEASIBILITY_RULES = range(2)              # selection.CONSTRAINT_HANDLING
FORM_CONSTRICTION, FORM_INERTIA = range(2)                              # pso.FORMS
TOPO_GLOBAL, TOPO_RING = range(2)                                       # pso.TOPOLOGIES
LEADER_ARCHIVE, LEADER_BEST = range(2)                                  # pso.LEADERS
