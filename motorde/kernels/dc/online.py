"""One window of the on-line loop (``families.dc_motor.online.solve_window``): the memory
re-evaluated (reading note 6), the induced initial population, the optimiser's generations (MDE,
or NSGA-II / PSO for Exp 4, chosen when compiling by the type of its settings), the memory cap and
the decision.

Tuples group what the reference keeps in one object, so the helpers' signatures read like the
reference's: W the window problem (``DCWindowProblem``), pop and child the populations
(``Population``: X, J, G, violation, feasible), de the ``DESettings``, online the
``OnlineSettings``.
"""
from __future__ import annotations

from collections import namedtuple

import numpy as np
from numba import njit, types
from numba.extending import overload

from motorde.kernels.dc.codes import (ALGO_NSGA2, D, DIR_PARETO_CROWDING, JIT, MUT_RAND_2_DIR, M_ALGO, M_CAP, M_GMAX,
    N_CON)
from motorde.kernels.dc.rng import draw_double
from motorde.kernels.dc.scalar import copy_row, nan_last_less, np_clip
from motorde.kernels.dc.window import G_KEPT, W_LOWER, W_UPPER, evaluate_rows
from motorde.kernels.dc.de import repair, trial_vectors
from motorde.kernels.dc.selection import (archive_insert, archive_update, child_survives, choose, column_max,
    front_mask, lp_distance, merge, rank_secondary)
from motorde.kernels.dc.nsga2 import constrained_rank_into, crowding_into, nsga2_generation, rank_and_crowding_into
from motorde.kernels.dc.pso import pso_generation, truncate_leaders


# The settings of the window's solve, as numba-typed named tuples (nopython mode builds and reads
# collections.namedtuple); the fields are the numpy reference's, option strings as their codes.
# DESettings: ``optimisers.mde.DESettings`` and the variant (mutation, crossover: MUT_*, CROSS_*;
# need_order: the variant uses the best or the order; n_idx: its distinct indices r1..r4;
# ranking: RANK_*; bounds: BH_*; tie_rule: TIE_*; survival: SURV_*; w1, w2, eta: DC eq. 27's
# L_p; sampler: SAMPLER_*; dir_order: DIR_*).
DESettings = namedtuple("DESettings", ["G_max", "need_order", "ranking", "n_idx", "mutation", "crossover", "F",
                                       "K", "CR", "bounds", "tie_rule", "survival", "w1", "w2", "eta", "sampler",
                                       "dir_order"])
# OnlineSettings: ``families.dc_motor.online.OnlineSettings`` (memory: memory.enabled; n_seed_max:
# floor(seed_fraction NP); rule: RULE_*; set_archive: decision.set archive; w1, w2, eta: the
# decision's L_p; cap: memory.cap, 0 for none).
OnlineSettings = namedtuple("OnlineSettings", ["NP", "memory", "reevaluate", "n_seed_max", "rule", "set_archive",
                                               "w1", "w2", "eta", "cap"])


@njit(**JIT)
def reevaluate_memory(W, aX, aJ, na):
    """The memory aX[:na] (6 columns), aJ[:na] (2) re-evaluated on the new window W, keeping
    its feasible non-dominated members in order (reading note 6; the first step of
    ``online.solve_window``: ``evaluate_population`` then ``_front_of``). Returns the new na."""
    mJ = np.empty((na, 2))
    mG = np.empty((na, G_KEPT))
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


@njit(**JIT)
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


@njit(**JIT)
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


@njit(**JIT)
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


@njit(**JIT)
def mde_generation(rng, W, pop, child, scratch, de, pareto):
    """One generation of ``mde.mde_optimise`` on the window W, pop updated in place: ranking,
    trial vectors, bound handling, evaluation, Algorithm 2's survival and the merge. pareto:
    the constrained ranks, crowding and their scratch, filled for rand/2/dir under
    ``optimiser.dir_order: pareto_crowding`` (``nsga2.rank_and_crowding`` of the population)."""
    X, J, G, viol, feas = pop
    cX, cJ, cG, cv, cf = child
    R, V, M, take, sec = scratch
    prank, pcrowd, rk, cw = pareto
    NP = X.shape[0]
    best = 0
    if de.need_order:
        best = rank_secondary(J, viol, feas, NP, de.ranking, de.w1, de.w2, de.eta, sec)
    if de.mutation == MUT_RAND_2_DIR and de.dir_order == DIR_PARETO_CROWDING:
        constrained_rank_into(J, viol, feas, NP, prank, rk)
        crowding_into(J, prank, NP, pcrowd, cw)
    trial_vectors(rng, de.mutation, de.crossover, de.n_idx, de.sampler, X, best, feas, sec, de.F, de.K, de.CR, R, V,
                  M, cX, de.dir_order, viol, J, prank, pcrowd)
    repair(cX, W[W_LOWER], W[W_UPPER], de.bounds, rng)
    evaluate_rows(W, cX, NP, cJ, cG, cv, cf)
    child_survives(rng, J, viol, feas, cJ, cv, cf, de.tie_rule, de.survival, take)
    merge(take, X, J, G, viol, feas, cX, cJ, cG, cv, cf)


@njit(**JIT)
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
    """The optimiser's scratch for a population of NP (ncon: the columns of G, ``window.G_KEPT``):
    MDE's (children, scratch) when opt is the :data:`DESettings`, :func:`moo_workspace` when it is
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
    compiling, by the type of opt: the :data:`DESettings` (``mde.mde_optimise``) or the NSGA-II /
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
        for _g in range(opt.G_max):
            mde_generation(rng, W, pop, ws[0], ws[1], opt, ws[2])
            if memory_on:
                if changed_only:
                    aX, aJ, na = archive_insert(aX, aJ, na, X, J, feas, take, NP)
                else:
                    aX, aJ, na = archive_update(aX, aJ, na, X, J, feas, NP)
        return aX, aJ, na, opt.G_max * NP
    return impl


@njit(**JIT)
def solve_window(rng, W, pop, ws, aX, aJ, na, have_memory, previous, span, online, opt):
    """``online.solve_window`` on the window W, with MDE (opt: the :data:`DESettings`) or NSGA-II /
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
    NP = online.NP
    memory_on = online.memory
    w1, w2, eta = online.w1, online.w2, online.eta
    X, J, G, viol, feas = pop
    fmask = np.empty(NP, np.bool_)
    n_eval = 0
    if memory_on and have_memory and na > 0 and online.reevaluate:
        n_eval += na
        na = reevaluate_memory(W, aX, aJ, na)
    n_start = na if (memory_on and have_memory) else 0
    induced_population(rng, X, aX, aJ, na, memory_on and have_memory and na > 0, previous, online.n_seed_max,
                       W[W_LOWER], span, w1, w2, eta)
    evaluate_rows(W, X, NP, J, G, viol, feas)
    n_eval += NP
    if memory_on:
        if not have_memory:
            na = 0
        aX, aJ, na = archive_update(aX, aJ, na, X, J, feas, NP)
        have_memory = True
    # with the memory re-evaluated, only the rows a generation replaced need offering to it
    aX, aJ, na, n_gen = optimise_window(rng, W, pop, ws, aX, aJ, na, memory_on, online.reevaluate, opt)
    n_eval += n_gen
    if memory_on:
        na = cap_memory(aX, aJ, na, online.cap, w1, w2, eta)
    chosen, cj0, cj1, c_feas, front_X, front_J, n_feas = decide(pop, aX, aJ, na, memory_on, online.set_archive,
                                                                online.rule, w1, w2, eta, fmask)
    if not memory_on:
        n_start = front_X.shape[0]
    return aX, aJ, na, have_memory, chosen, cj0, cj1, c_feas, front_X, front_J, n_feas, n_eval, n_start


@njit(**JIT)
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


@njit(**JIT)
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
