"""One window of the on-line optimisation: induced initial population, optimiser, decision.

This is Algorithm 1 lines 7-29 around any population optimiser (MDE, NSGA-II, PSO):

* memory re-evaluation (reading note 6): the stored J of the external memory were computed
  on the previous window; ``reevaluate`` recomputes them on the new one and drops members
  that became dominated or infeasible;
* induced initial population (IIP): at most ``floor(seed_fraction * NP)`` members of the
  memory, the best by L_p when it holds more; otherwise the previous p_bar (``previous``;
  None for ``memory.seed_previous: none``: no seed); the rest uniform in the box;
* the optimiser's generations, updating the memory each generation (line 25);
* ``memory.cap`` (a mean_nds reading, issue 11): a memory larger than ``cap`` after the
  generations keeps its ``cap`` best members by L_p, the rule Sec. III.B.4 uses to pick seeds
  from a large memory; the decision and the next window see the capped memory;
* the decision maker: L_p (DC eq. 27) or lowest J1 over the memory or the last population.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from motorde.core.problem import Population, Problem, evaluate_population
from motorde.families.dc_motor.options import DECISION_SETS
from motorde.optimisers.archive import update_archive
from motorde.optimisers.decision import choose, lp_distance
from motorde.optimisers.pareto import nondominated_mask

Optimiser = Callable[[Problem, Population, "Population | None", np.random.Generator], tuple]


@dataclass(frozen=True)
class OnlineSettings:
    NP: int
    memory: bool
    reevaluate: bool
    seed_fraction: float
    decision_rule: str
    decision_set: str
    weights: tuple[float, float]
    eta: float
    violation_measure: str
    cap: int = 0                # memory.cap: at most this many members after each window (0: uncapped)


@dataclass
class WindowOutcome:
    chosen: np.ndarray          # (D,) raw choice of the decision maker
    chosen_J: np.ndarray        # (M,)
    chosen_feasible: bool
    memory: Population | None   # carried to the next window
    front: Population           # feasible non-dominated set the decision saw
    n_feasible: int             # feasible members of the last population
    n_start: int                # memory members the window started from (len(front) without memory)


def _front_of(pop: Population) -> Population:
    feas = pop.take(np.flatnonzero(pop.feasible))
    return feas.take(np.flatnonzero(nondominated_mask(feas.J)))


def _lp_best(J: np.ndarray, n: int, s: OnlineSettings) -> np.ndarray:
    """Ascending indices of the n members of J (N, M) with the smallest L_p (DC eq. 27, nadir
    over J itself, ties to the earlier member): Sec. III.B.4's "best compromises" of a memory."""
    best = np.argsort(lp_distance(J, np.asarray(s.weights), s.eta), kind="stable")
    return np.sort(best[:n])


def solve_window(problem: Problem, optimise: Optimiser, memory: Population | None,
                 previous: np.ndarray | None, rng: np.random.Generator, s: OnlineSettings) -> WindowOutcome:
    if s.memory and memory is not None and len(memory) > 0:
        if s.reevaluate:
            memory = evaluate_population(problem, memory.X, s.violation_measure)
            memory = _front_of(memory)
    n_start = len(memory) if s.memory and memory is not None else 0
    n_seed_max = int(np.floor(s.seed_fraction * s.NP))
    if s.memory and memory is not None and len(memory) > 0:
        seeds = memory.X
        if len(memory) > n_seed_max:
            seeds = memory.X[_lp_best(memory.J, n_seed_max, s)]
    elif previous is not None:
        seeds = previous[None, :]
    else:  # memory.seed_previous none: nothing carries over
        seeds = np.empty((0, problem.n_var))
    seeds = seeds[:s.NP]
    fresh = problem.lower + rng.random((s.NP - len(seeds), problem.n_var)) * (problem.upper - problem.lower)
    pop = evaluate_population(problem, np.concatenate([seeds, fresh]), s.violation_measure)
    archive = None
    if s.memory:
        base = memory if memory is not None else Population.empty(problem.n_var, problem.n_obj, pop.G.shape[1])
        archive = update_archive(base, pop)
    pop, archive = optimise(problem, pop, archive, rng)
    if s.memory and s.cap and len(archive) > s.cap:
        archive = archive.take(_lp_best(archive.J, s.cap, s))
    last_front = _front_of(pop)
    if s.memory and s.decision_set == DECISION_SETS.archive and archive is not None and len(archive) > 0:
        decide_from = archive
    else:
        decide_from = pop
    k = choose(decide_from, s.decision_rule, np.asarray(s.weights), s.eta)
    front = archive if (s.memory and archive is not None and len(archive) > 0) else last_front
    return WindowOutcome(decide_from.X[k].copy(), decide_from.J[k].copy(), bool(decide_from.feasible[k]),
                         archive if s.memory else None, front, int(pop.feasible.sum()),
                         n_start if s.memory else len(front))
