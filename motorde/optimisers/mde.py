"""MDE-IIP-NDSM's inner loop (Algorithm 1 lines 15-27) for one window.

The induced initial population and the choice of the compromise are done by the on-line
loop (:mod:`motorde.families.dc_motor.online`), so that the same loop can drive NSGA-II and PSO.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from motorde.core.problem import Population, Problem, evaluate_population
from motorde.optimisers.archive import update_archive
from motorde.optimisers.de_variants import DIR_ORDERS, get_variant, repair, trial_vectors
from motorde.optimisers.decision import rank_positions
from motorde.optimisers.pareto import dominates
from motorde.optimisers.selection import child_survives, merge


@dataclass(frozen=True)
class DESettings:
    """Parameters of one DE variant run.

    NP, G_max, CR: population size, generations, crossover rate (Table 2 / Sec. IV);
    F, K: scale and combination factors (Table 2); ranking: how "best" and rand/2/dir's
    order are defined (reading note 10); the rest select readings of notes 4, 5 and 10.
    """

    variant: str
    F: float
    K: float
    CR: float
    NP: int
    G_max: int
    ranking: str = "lp"
    lp_weights: tuple[float, float] = (0.8, 0.2)
    lp_eta: float = 2.0
    tie_rule: str = "coin"
    survival: str = "pareto"
    bounds_handling: str = "constraint"
    violation_measure: str = "count"
    current_to_rand_bin_base: str = "r3"
    # how the distinct indices of Algorithm 1 line 16 are drawn (de_variants.INDEX_SAMPLERS)
    index_sampler: str = "sequential"
    dir_order: str = "ranking"  # rand/2/dir's "f(w1) < f(w2)" (reading note 18, de_variants.DIR_ORDERS)
    # CVT paper Sec. 4.3: F drawn per generation, uniformly in F_range, from the run's
    # Generator. None (default) keeps the fixed F and draws nothing extra.
    F_range: tuple[float, float] | None = None


def dir_precedence(pop: Population, mode: str, order: np.ndarray):
    """rand/2/dir's order on ``pop`` under ``optimiser.dir_order`` (``de_variants.DIR_ORDERS``):
    ``precedes(q, p)`` over index arrays, True where q comes strictly before p. ``order``: the
    rank positions of optimiser.ranking (used by ``ranking``)."""
    if mode == DIR_ORDERS.ranking:
        return lambda q, p: order[q] < order[p]
    if mode == DIR_ORDERS.pareto_crowding:
        from motorde.optimisers.nsga2 import rank_and_crowding  # Deb's constrained rank and crowding

        rank, crowd = rank_and_crowding(pop)
        return lambda q, p: (rank[q] < rank[p]) | ((rank[q] == rank[p]) & (crowd[q] > crowd[p]))
    if mode == DIR_ORDERS.feasibility_rules:
        feas, viol, J = pop.feasible, pop.violation, pop.J
        return lambda q, p: (feas[q] & ~feas[p]) | (~feas[q] & ~feas[p] & (viol[q] < viol[p])) | \
            (feas[q] & feas[p] & dominates(J[q], J[p]))
    if mode == DIR_ORDERS.draw:
        return lambda q, p: np.zeros(np.shape(q), dtype=bool)
    raise ValueError(f"dir_order {mode!r}: allowed {', '.join(DIR_ORDERS)}")


def mde_optimise(problem: Problem, pop: Population, archive: Population | None,
                 rng: np.random.Generator, s: DESettings) -> tuple[Population, Population | None]:
    """Run G_max generations of DE from ``pop``; update ``archive`` (None: no memory) each one."""
    variant = get_variant(s.variant, s.current_to_rand_bin_base)
    weights = np.asarray(s.lp_weights)
    need_order = variant.uses_best or variant.uses_order
    order = np.zeros(len(pop), dtype=int)
    for _ in range(s.G_max):
        if need_order:
            order = rank_positions(pop, s.ranking, weights, s.lp_eta)
        F = s.F if s.F_range is None else float(rng.uniform(s.F_range[0], s.F_range[1]))
        before = dir_precedence(pop, s.dir_order, order) if variant.uses_order else None
        U = trial_vectors(variant, pop.X, order, F, s.K, s.CR, rng, s.index_sampler, before)
        U = repair(U, problem.lower, problem.upper, s.bounds_handling, rng)
        child = evaluate_population(problem, U, s.violation_measure)
        pop = merge(pop, child, child_survives(pop, child, rng, s.tie_rule, s.survival))
        if archive is not None:
            archive = update_archive(archive, pop)
    return pop, archive
