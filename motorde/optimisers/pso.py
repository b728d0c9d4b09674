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

[32] is a survey of several PSO forms; the readings of Exp 4 (docs/reproduction-exp4.md) are
params of the algorithm entry, each default the form above:

* ``form``: ``constriction`` (above) or ``inertia``, v <- w v + U(0, phi1) (x) (p_i - x_i) +
  U(0, phi2) (x) (p_g - x_i) with w decreasing linearly from ``w_start`` to ``w_end`` over the
  window's G_max generations (Shi and Eberhart's schedule, 0.9 to 0.4, in Poli et al. 2007);
* ``topology``: ``global`` (every particle's leader from the whole swarm) or ``ring`` (from its
  neighbourhood i-1, i, i+1 of particle indices, cyclic; Poli et al.'s lbest);
* ``leader``: ``archive`` (from the non-dominated positions, above; on a ring, a member drawn
  uniformly from the neighbourhood's personal bests that no other of them constrained-dominates)
  or ``best`` (the neighbourhood's best personal best in the constrained order of
  ``optimiser.ranking``, feasible first by L_p or J1, infeasible by violation: the single "best"
  of [32] with the DE's definition of best, reading note 10);
* ``constraint_handling``: ``feasibility_rules`` (the personal-best rule above, with its coin) or
  ``constrained_domination`` (Deb's: a personal best is replaced only by a position that
  constrained-dominates it);
* ``v_max``: the velocity clamp, null for none.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from motorde.core.problem import Population, Problem, evaluate_population
from motorde.core.schema import Field
from motorde.core.choices import choices
from motorde.optimisers.archive import update_archive
from motorde.optimisers.decision import rank_positions
from motorde.optimisers.nsga2 import crowding_distance
from motorde.optimisers.pareto import dominates
from motorde.optimisers.selection import CONSTRAINT_HANDLING, merge

# the readings of [32] (module docstring); positions are the kernel's codes (dc_kernels.FORM_* ...)
FORMS = choices("PsoForms", "constriction inertia")
TOPOLOGIES = ("global", "ring")  # a plain tuple: "global" is a keyword, no named-tuple field
LEADERS = choices("PsoLeaders", "archive best")

PARAMS_SCHEMA = {
    "chi": Field(float, 0.7298, "Constriction coefficient chi (Clerc and Kennedy 2002; Poli et al. 2007).",
                 low=0.0, high=1.0, low_open=True),
    "phi1": Field(float, 2.05, "Cognitive acceleration phi1 (Poli et al. 2007: 2.05).", low=0.0),
    "phi2": Field(float, 2.05, "Social acceleration phi2 (Poli et al. 2007: 2.05).", low=0.0),
    "v_max": Field(float, 1.0, "Velocity limit per component as a fraction of the box width; null = none.",
                   low=0.0, low_open=True, nullable=True),
    "n_leaders": Field(int, None, "Size cap of the leader archive (crowding truncation); null = NP.",
                       low=1, nullable=True),
    "constraint_handling": Field(str, CONSTRAINT_HANDLING.feasibility_rules, "Personal-best update under the "
                                 "constraints: the paper's feasibility rules (a coin between mutually non-dominated "
                                 "positions) or Deb's constrained domination (replaced only when dominated).",
                                 choices=CONSTRAINT_HANDLING),
    "form": Field(str, FORMS.constriction, "Velocity update of Poli et al. 2007: Clerc's constriction chi, or an "
                  "inertia weight w decreasing linearly from w_start to w_end over the generations.", choices=FORMS),
    "w_start": Field(float, 0.9, "Inertia weight at the first generation (form inertia; Shi and Eberhart: 0.9).",
                     low=0.0),
    "w_end": Field(float, 0.4, "Inertia weight at the last generation (form inertia; Shi and Eberhart: 0.4).",
                   low=0.0),
    "topology": Field(str, TOPOLOGIES[0], "Neighbourhood of each particle's leader: the whole swarm, or the "
                      "ring i-1, i, i+1.", choices=TOPOLOGIES),
    "leader": Field(str, LEADERS.archive, "Leader: from the non-dominated positions (a crowding tournament over the "
                    "leader archive; on a ring, among the neighbourhood's non-dominated personal bests), or the "
                    "neighbourhood's best personal best by optimiser.ranking.", choices=LEADERS),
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
    constraint_handling: str = CONSTRAINT_HANDLING.feasibility_rules
    form: str = FORMS.constriction
    w_start: float = 0.9
    w_end: float = 0.4
    topology: str = "global"
    leader: str = LEADERS.archive
    violation_measure: str = "count"
    engine: str = "numpy"  # "numba": crowding distances compiled (same floats), see nsga2
    # "best" for leader: best (optimiser.ranking, decision.weights, decision.eta; the registry fills them)
    ranking: str = "lp"
    lp_weights: tuple[float, float] = (0.8, 0.2)
    lp_eta: float = 2.0


def better_by_feasibility(new: Population, old: Population, rng: np.random.Generator,
                          handling: str = CONSTRAINT_HANDLING.feasibility_rules) -> np.ndarray:
    """(N,) bool, True where ``new`` replaces ``old`` (personal-best update rule).

    The coin for the mutually non-dominated case is drawn for every row, so the random stream
    does not depend on the data; ``constrained_domination`` does not use it (a mutually
    non-dominated position leaves the personal best as it is).
    """
    coin = rng.random(len(new)) < 0.5
    nf, of = new.feasible, old.feasible
    n_dom = dominates(new.J, old.J)
    o_dom = dominates(old.J, new.J)
    if handling == CONSTRAINT_HANDLING.constrained_domination:
        both_feasible = n_dom
    else:
        both_feasible = n_dom | (~n_dom & ~o_dom & coin)
    return np.where(nf & of, both_feasible, np.where(nf | of, nf, new.violation < old.violation))


def constrained_dominates(pop: Population, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(n,) bool: member a[k] constrained-dominates b[k] (Deb et al. 2002, Sec. V)."""
    fa, fb = pop.feasible[a], pop.feasible[b]
    return np.where(fa & fb, dominates(pop.J[a], pop.J[b]),
                    np.where(fa | fb, fa, pop.violation[a] < pop.violation[b]))


def ring(n: int) -> np.ndarray:
    """(n, 3) the ring neighbourhood of every particle: i-1, i, i+1 (cyclic)."""
    i = np.arange(n)
    return np.stack([(i - 1) % n, i, (i + 1) % n], axis=1)


def local_leaders(pbest: Population, rng: np.random.Generator) -> np.ndarray:
    """(NP,) index of each particle's leader on the ring with leaders from the non-dominated set:
    of the personal bests of i-1, i, i+1, those no other of the three constrained-dominates, one
    drawn with a uniform per particle (the u-th of the m kept, in neighbourhood order)."""
    nb = ring(len(pbest))
    u = rng.random(len(pbest))
    kept = np.ones(nb.shape, dtype=bool)
    for c in range(3):
        for o in range(3):
            if o != c:
                kept[:, c] &= ~constrained_dominates(pbest, nb[:, o], nb[:, c])
    m = kept.sum(axis=1)
    pick = (u * m).astype(np.int64)  # the pick-th kept member, in neighbourhood order
    pos = np.cumsum(kept, axis=1) - 1
    col = np.argmax(kept & (pos == pick[:, None]), axis=1)
    return nb[np.arange(len(pbest)), col]


def best_leaders(pbest: Population, s: "PSOSettings") -> np.ndarray:
    """(NP,) index of each particle's leader with ``leader: best``: the personal best first in
    the constrained order of ``optimiser.ranking`` (``decision.rank_positions``), over the whole
    swarm or over the ring neighbourhood."""
    pos = rank_positions(pbest, s.ranking, np.asarray(s.lp_weights), s.lp_eta)
    if s.topology == "ring":
        nb = ring(len(pbest))
        return nb[np.arange(len(pbest)), np.argmin(pos[nb], axis=1)]
    return np.full(len(pbest), int(np.argmin(pos)))


def inertia_weight(g: int, s: "PSOSettings") -> float:
    """w of generation g (0-based) of G_max: w_start, linearly to w_end at the last."""
    return s.w_start if s.G_max == 1 else s.w_start + (s.w_end - s.w_start) * g / (s.G_max - 1)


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
    for g in range(s.G_max):
        if s.leader == LEADERS.best:
            L = pbest.X[best_leaders(pbest, s)]
        elif s.topology == "ring":
            L = pbest.X[local_leaders(pbest, rng)]
        else:
            L = choose_leaders(leaders, pbest, rng, s.engine)
        r1 = rng.random(X.shape)
        r2 = rng.random(X.shape)
        if s.form == FORMS.inertia:
            V = inertia_weight(g, s) * V + s.phi1 * r1 * (pbest.X - X) + s.phi2 * r2 * (L - X)
        else:
            V = s.chi * (V + s.phi1 * r1 * (pbest.X - X) + s.phi2 * r2 * (L - X))
        if vlim is not None:
            V = np.clip(V, -vlim, vlim)
        X = X + V
        out = (X < lower) | (X > upper)
        X = np.clip(X, lower, upper)
        V = np.where(out, 0.0, V)  # absorbing walls
        swarm = evaluate_population(problem, X, s.violation_measure)
        pbest = merge(pbest, swarm, better_by_feasibility(swarm, pbest, rng, s.constraint_handling))
        leaders = truncate_by_crowding(update_archive(leaders, swarm), cap, s.engine)
        if archive is not None:
            archive = update_archive(archive, swarm)
    return pbest, archive

