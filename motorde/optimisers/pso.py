"""Multi-objective constrained PSO (Poli, Kennedy and Blackwell 2007; the DC-motor paper's [32]).

The particle update is the canonical constricted PSO of Poli et al. (2007, Sec. 2.4,
Clerc and Kennedy 2002):

    v <- chi * (v + U(0, phi1) (x) (p_i - x_i) + U(0, phi2) (x) (p_g - x_i)),   x <- x + v

with chi = 0.7298 and phi1 = phi2 = 2.05 (phi = 4.1), fresh uniform numbers per particle and
dimension, zero initial velocities, and each velocity component limited to ``v_max`` times the
box width (Eberhart and Shi's advice, quoted by Poli et al., to combine constriction with
V_max = X_max).

The paper does not say how personal and global leaders are picked on a constrained two-objective
problem. Our mechanism (documented in docs/reproduction-exp4.md):

* **personal best** p_i: replaced by the new position when the new position is better by the
  same feasibility rules as the DE's selection (Algorithm 2): feasible beats infeasible; two
  infeasible, the strictly smaller violation; two feasible, the dominating one; mutually
  non-dominated, a fair coin (as in Coello et al.'s MOPSO);
* **global leader** p_g: a *leader archive* holds the feasible non-dominated positions the swarm
  has visited, truncated to ``n_leaders`` members by crowding distance (Deb et al. 2002). Each
  particle draws its own leader every generation by a binary tournament on crowding distance
  (the less crowded wins), which spreads the swarm along the front (Sierra and Coello's
  OMOPSO). While no feasible position is known, the leader is the winner of a binary
  tournament between two random personal bests, the smaller violation winning: the swarm is
  first pulled towards the feasible region.
* **bounds**: a position component leaving the box is put back on the bound and that velocity
  component set to zero ("absorbing walls"), so the swarm never spends evaluations outside.

The population handed back to the on-line loop is the set of personal bests (NP members): like
NSGA-II's survivors, it is the elitist memory of the swarm.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from motorde.core.problem import Population, Problem, evaluate_population
from motorde.core.schema import Field
from motorde.optimisers.archive import update_archive
from motorde.optimisers.nsga2 import crowding_distance
from motorde.optimisers.pareto import dominates
from motorde.optimisers.selection import merge

PARAMS_SCHEMA = {
    "chi": Field(float, 0.7298, "Constriction coefficient chi (Clerc and Kennedy 2002; Poli et al. 2007).",
                 low=0.0, high=1.0, low_open=True),
    "phi1": Field(float, 2.05, "Cognitive acceleration phi1 (Poli et al. 2007: 2.05).", low=0.0),
    "phi2": Field(float, 2.05, "Social acceleration phi2 (Poli et al. 2007: 2.05).", low=0.0),
    "v_max": Field(float, 1.0, "Velocity limit per component as a fraction of the box width; null = none.",
                   low=0.0, low_open=True, nullable=True),
    "n_leaders": Field(int, None, "Size cap of the leader archive (crowding truncation); null = NP.",
                       low=1, nullable=True),
}


@dataclass(frozen=True)
class PSOSettings:
    """NP: swarm size; G_max: generations; the rest as in :data:`PARAMS_SCHEMA`."""

    NP: int
    G_max: int
    chi: float = 0.7298
    phi1: float = 2.05
    phi2: float = 2.05
    v_max: float | None = 1.0
    n_leaders: int | None = None
    violation_measure: str = "count"
    engine: str = "numpy"  # "numba": crowding distances compiled (same floats), see nsga2


def better_by_feasibility(new: Population, old: Population, rng: np.random.Generator) -> np.ndarray:
    """(N,) bool, True where ``new`` replaces ``old`` (personal-best update rule).

    The coin for the mutually non-dominated case is drawn for every row, so the random stream
    does not depend on the data.
    """
    coin = rng.random(len(new)) < 0.5
    nf, of = new.feasible, old.feasible
    n_dom = dominates(new.J, old.J)
    o_dom = dominates(old.J, new.J)
    both_feasible = n_dom | (~n_dom & ~o_dom & coin)
    return np.where(nf & of, both_feasible, np.where(nf | of, nf, new.violation < old.violation))


def truncate_by_crowding(front: Population, cap: int, engine: str = "numpy") -> Population:
    """At most ``cap`` members of a non-dominated set, the least crowded kept (order preserved)."""
    if len(front) <= cap:
        return front
    crowd = crowding_distance(front.J, np.zeros(len(front), dtype=int), engine)
    keep = np.sort(np.argsort(-crowd, kind="stable")[:cap])
    return front.take(keep)


def choose_leaders(leaders: Population, pbest: Population, rng: np.random.Generator,
                   engine: str = "numpy") -> np.ndarray:
    """(NP, D) one global leader per particle (binary tournaments, see the module docstring)."""
    n = len(pbest)
    if len(leaders) > 0:
        crowd = crowding_distance(leaders.J, np.zeros(len(leaders), dtype=int), engine)
        a, b = rng.integers(len(leaders), size=(2, n))
        coin = rng.random(n) < 0.5
        win = np.where((crowd[a] > crowd[b]) | ((crowd[a] == crowd[b]) & coin), a, b)
        return leaders.X[win]
    a, b = rng.integers(n, size=(2, n))
    coin = rng.random(n) < 0.5
    va, vb = pbest.violation[a], pbest.violation[b]
    win = np.where((va < vb) | ((va == vb) & coin), a, b)
    return pbest.X[win]


def pso_optimise(problem: Problem, pop: Population, archive: Population | None,
                 rng: np.random.Generator, s: PSOSettings) -> tuple[Population, Population | None]:
    """Run G_max PSO generations from the evaluated swarm ``pop`` (NP particles, at rest).

    NP evaluations per generation. Returns the personal bests and the updated ``archive``
    (None stays None); the archive receives each generation's evaluated positions.
    """
    lower, upper = np.asarray(problem.lower, float), np.asarray(problem.upper, float)
    width = upper - lower
    cap = s.NP if s.n_leaders is None else s.n_leaders
    X = np.clip(pop.X, lower, upper)  # seeds from the memory may sit on / past a bound
    V = np.zeros_like(X)
    vlim = None if s.v_max is None else s.v_max * width
    pbest = pop
    empty = Population.empty(pop.X.shape[1], pop.J.shape[1], pop.G.shape[1])
    leaders = truncate_by_crowding(update_archive(empty, pop), cap, s.engine)
    for _ in range(s.G_max):
        L = choose_leaders(leaders, pbest, rng, s.engine)
        r1 = rng.random(X.shape)
        r2 = rng.random(X.shape)
        V = s.chi * (V + s.phi1 * r1 * (pbest.X - X) + s.phi2 * r2 * (L - X))
        if vlim is not None:
            V = np.clip(V, -vlim, vlim)
        X = X + V
        out = (X < lower) | (X > upper)
        X = np.clip(X, lower, upper)
        V = np.where(out, 0.0, V)  # absorbing walls
        swarm = evaluate_population(problem, X, s.violation_measure)
        pbest = merge(pbest, swarm, better_by_feasibility(swarm, pbest, rng))
        leaders = truncate_by_crowding(update_archive(leaders, swarm), cap, s.engine)
        if archive is not None:
            archive = update_archive(archive, swarm)
    return pbest, archive

