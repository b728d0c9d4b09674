"""NSGA-II (Deb, Pratap, Agarwal and Meyarivan 2002; the DC-motor paper's [31]).

One generation: binary tournament on the crowded-comparison operator (rank first, then
crowding distance), simulated binary crossover (SBX, eta_c, p_c), polynomial mutation (eta_m,
p_m = 1/D by default), evaluation of the NP children, then (mu + lambda) survival of the NP best
of parents U children by constrained non-domination rank and crowding distance.

Constraints follow Deb's constraint-domination (Sec. V of the NSGA-II paper): a feasible
solution beats an infeasible one, two infeasible solutions are compared by their scalar
violation, two feasible ones by Pareto dominance. In terms of fronts: all feasible members
are ranked by fast non-dominated sorting; infeasible members come after every feasible front,
one front per distinct violation value, smaller violation first.

``constraint_handling: feasibility_rules`` (the paper's Sec. III.B.2 rules given to NSGA-II, a
reading of Exp 4) replaces the crowded-comparison tournament of the mating selection by those
rules between the two competitors (feasible first, smaller violation, Pareto dominance, a fair
coin otherwise: rank and crowding are not consulted); the (mu + lambda) survival, which needs an
order of the whole set, keeps Deb's constrained non-dominated sort.

SBX and the mutation are the *bounded* versions of Deb's reference C code (as in pymoo), so
children always stay in the box [lower, upper]: no bound handling is needed.

Everything is vectorised over the population; the only loops are over generations, over the
fronts in the non-dominated sort and over the M objectives in the crowding distance.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from motorde.core.portable import power
from motorde.core.problem import Population, Problem, evaluate_population
from motorde.core.schema import Field
from motorde.optimisers.archive import update_archive
from motorde.optimisers.pareto import nondominated_sort
from motorde.optimisers.selection import CONSTRAINT_HANDLING, feasibility_rules_wins

PARAMS_SCHEMA = {
    "eta_c": Field(float, 20.0, "SBX distribution index eta_c (Deb et al. 2002: 20).", low=0.0),
    "p_c": Field(float, 0.9, "Probability that a parent pair is crossed (Deb et al. 2002: 0.9).",
                 low=0.0, high=1.0),
    "p_var": Field(float, 0.5, "Per-variable probability of SBX within a crossed pair (Deb's code: 0.5).",
                   low=0.0, high=1.0),
    "eta_m": Field(float, 20.0, "Polynomial-mutation distribution index eta_m (Deb et al. 2002: 20).",
                   low=0.0),
    "p_m": Field(float, None, "Per-variable mutation probability; null = 1/D (Deb et al. 2002).",
                 low=0.0, high=1.0, nullable=True),
    "constraint_handling": Field(str, CONSTRAINT_HANDLING.constrained_domination, "Mating tournament under the "
                                 "constraints: Deb et al. 2002's crowded comparison on constrained-domination ranks, "
                                 "or the paper's feasibility rules (Sec. III.B.2) between the two competitors.",
                                 choices=CONSTRAINT_HANDLING),
}


@dataclass(frozen=True)
class NSGA2Settings:
    """NP: population size; G_max: generations; operators as in :data:`PARAMS_SCHEMA`."""

    NP: int
    G_max: int
    eta_c: float = 20.0
    p_c: float = 0.9
    p_var: float = 0.5
    eta_m: float = 20.0
    p_m: float | None = None
    constraint_handling: str = CONSTRAINT_HANDLING.constrained_domination
    violation_measure: str = "count"
    # "numba": front ranks and crowding distances from motorde.kernels.moo_kernels (the same
    # integers and floats as the numpy code, see tests/families/dc_motor/test_exp4_engines.py)
    engine: str = "numpy"


# --- ranking ----------------------------------------------------------------------------------

def _nondominated_sort(J: np.ndarray, engine: str) -> np.ndarray:
    if engine == "numba":
        from motorde.kernels.moo_kernels import nondominated_rank  # numba loads only when used
        return nondominated_rank(np.ascontiguousarray(J, dtype=float))
    return nondominated_sort(J)


def constrained_rank(pop: Population, engine: str = "numpy") -> np.ndarray:
    """(N,) front index under constraint-domination (0 = best front).

    Feasible members: fast non-dominated sort of J. Infeasible members: after the last
    feasible front, grouped by equal violation (a infeasible dominates b iff v_a < v_b).
    ``engine`` "numba" sorts with the compiled kernel (same ranks).
    """
    n = len(pop)
    rank = np.zeros(n, dtype=int)
    feas = pop.feasible
    n_feasible_fronts = 0
    if feas.any():
        r = _nondominated_sort(pop.J[feas], engine)
        rank[feas] = r
        n_feasible_fronts = int(r.max()) + 1
    if (~feas).any():
        _, dense = np.unique(pop.violation[~feas], return_inverse=True)
        rank[~feas] = n_feasible_fronts + dense.reshape(-1)
    return rank


def crowding_distance(J: np.ndarray, rank: np.ndarray, engine: str = "numpy") -> np.ndarray:
    """(N,) crowding distance of every row of J (N, M) within its own front ``rank`` (N,).

    Deb et al. 2002, Fig. 4: for each objective, sort the front, give the two extremes an
    infinite distance and every other member the normalised gap between its neighbours,
    (f_next - f_prev) / (f_max - f_min) over the front. A front of one or two members is all
    extremes. Non-finite objectives (failed evaluations, always in the worst front) are
    replaced by the column's largest finite value so they do not produce NaN. ``engine``
    "numba" runs the per-objective loop compiled (the same floats, bit for bit).
    """
    n, m = J.shape
    dist = np.zeros(n)
    if n == 0:
        return dist
    finite = np.isfinite(J)
    col_max = np.where(finite, J, -np.inf).max(axis=0)
    Jf = np.where(finite, J, np.where(np.isfinite(col_max), col_max, 0.0)[None, :])
    if engine == "numba":
        from motorde.kernels.moo_kernels import crowding_finite
        return crowding_finite(np.ascontiguousarray(Jf, dtype=float), np.ascontiguousarray(rank, dtype=np.int64))
    for k in range(m):
        order = np.lexsort((Jf[:, k], rank))          # by front, then by objective k
        r_s, v_s = rank[order], Jf[order, k]
        # front starts / ends in sorted order; slicing instead of np.r_ (which dominated the
        # profile of the Exp-4 loop: ~2,500 calls per window set)
        brk = r_s[1:] != r_s[:-1]
        first = np.empty(n, dtype=bool)
        first[0], first[1:] = True, brk
        last = np.empty(n, dtype=bool)
        last[-1], last[:-1] = True, brk
        # range of objective k within each member's front
        front_id = np.cumsum(first) - 1
        span = (v_s[last] - v_s[first])[front_id]
        d = np.full(n, np.inf)
        if n > 2:
            # interior members (extremes are overwritten below): the gap between neighbours,
            # the same expression (f_next - f_prev) / span as Deb's, element for element
            sp = span[1:-1]
            with np.errstate(invalid="ignore", divide="ignore"):
                d[1:-1] = np.where(sp > 0, (v_s[2:] - v_s[:-2]) / np.where(sp > 0, sp, 1.0), 0.0)
            d[first | last] = np.inf
        dist[order] += d
    return dist


def rank_and_crowding(pop: Population, engine: str = "numpy") -> tuple[np.ndarray, np.ndarray]:
    """Constrained front rank (N,) and crowding distance (N,) of ``pop``."""
    rank = constrained_rank(pop, engine)
    return rank, crowding_distance(pop.J, rank, engine)


def survive(pop: Population, n_keep: int, rng: np.random.Generator,
            engine: str = "numpy") -> tuple[Population, np.ndarray, np.ndarray]:
    """The ``n_keep`` best of ``pop`` by (rank ascending, crowding descending).

    Filling whole fronts in order and cutting the last one by crowding distance (Deb et al.
    2002, Fig. 2) is the same as this lexicographic order, since crowding is per front. Exact
    ties (e.g. several infinite extremes) are broken at random rather than by index, so that
    the population order carries no bias. Returns the survivors and their rank and crowding.
    """
    rank, crowd = rank_and_crowding(pop, engine)
    order = np.lexsort((rng.random(len(pop)), -crowd, rank))[:n_keep]
    return pop.take(order), rank[order], crowd[order]


def tournament(rank: np.ndarray, crowd: np.ndarray, n_winners: int, rng: np.random.Generator) -> np.ndarray:
    """(n_winners,) indices chosen by binary tournaments on the crowded-comparison operator.

    As in Deb's code, competitors come from concatenated random permutations so that every
    member takes part in (about) the same number of tournaments. Lower rank wins; equal rank,
    larger crowding wins; complete ties go to a fair coin.
    """
    n = rank.shape[0]
    n_perm = int(np.ceil(2 * n_winners / n))
    perm = np.concatenate([rng.permutation(n) for _ in range(n_perm)])[: 2 * n_winners]
    a, b = perm[0::2], perm[1::2]
    coin = rng.random(n_winners) < 0.5
    a_wins = (rank[a] < rank[b]) | ((rank[a] == rank[b]) & ((crowd[a] > crowd[b]) | ((crowd[a] == crowd[b]) & coin)))
    return np.where(a_wins, a, b)


def rules_tournament(pop: Population, n_winners: int, rng: np.random.Generator) -> np.ndarray:
    """(n_winners,) indices chosen by binary tournaments on the paper's feasibility rules
    (``selection.feasibility_rules_wins``), the competitors and coins drawn as :func:`tournament`
    draws them."""
    n = len(pop)
    n_perm = int(np.ceil(2 * n_winners / n))
    perm = np.concatenate([rng.permutation(n) for _ in range(n_perm)])[: 2 * n_winners]
    a, b = perm[0::2], perm[1::2]
    coin = rng.random(n_winners) < 0.5
    return np.where(feasibility_rules_wins(pop.J, pop.violation, pop.feasible, a, b, coin), a, b)


# --- variation --------------------------------------------------------------------------------

def sbx(P1: np.ndarray, P2: np.ndarray, lower: np.ndarray, upper: np.ndarray, eta: float, p_c: float,
        p_var: float, rng: np.random.Generator) -> tuple[np.ndarray, np.ndarray]:
    """Bounded simulated binary crossover of parent pairs P1, P2 (n_pairs, D) -> two children.

    Deb's reference implementation: a pair is crossed with probability p_c; within it every
    variable with probability p_var (and only if the parents differ by more than 1e-14).
    The spread factor beta_q uses the distance to the nearer bound, so children stay in
    [lower, upper]; each crossed variable's two children are swapped with probability 1/2.
    All random numbers are drawn for every entry so the stream does not depend on the data.
    """
    n, d = P1.shape
    pair = rng.random(n) < p_c
    var = rng.random((n, d)) < p_var
    u = rng.random((n, d))
    swap = rng.random((n, d)) < 0.5
    cross = pair[:, None] & var & (np.abs(P1 - P2) > 1e-14) & (upper > lower)[None, :]
    y1 = np.minimum(P1, P2)
    y2 = np.maximum(P1, P2)
    delta = np.where(cross, y2 - y1, 1.0)  # dummy 1.0 where not crossed, keeps the algebra finite
    lo = np.broadcast_to(lower, P1.shape)
    hi = np.broadcast_to(upper, P1.shape)

    def betaq(beta: np.ndarray) -> np.ndarray:
        alpha = 2.0 - power(beta, -(eta + 1.0))
        inner = np.where(u <= 1.0 / alpha, u * alpha, 1.0 / np.maximum(2.0 - u * alpha, 1e-300))
        return power(inner, 1.0 / (eta + 1.0))

    c1 = 0.5 * ((y1 + y2) - betaq(1.0 + 2.0 * (y1 - lo) / delta) * delta)
    c2 = 0.5 * ((y1 + y2) + betaq(1.0 + 2.0 * (hi - y2) / delta) * delta)
    c1, c2 = np.clip(c1, lo, hi), np.clip(c2, lo, hi)
    c1, c2 = np.where(swap, c2, c1), np.where(swap, c1, c2)
    return np.where(cross, c1, P1), np.where(cross, c2, P2)


def polynomial_mutation(X: np.ndarray, lower: np.ndarray, upper: np.ndarray, eta: float, p_m: float,
                        rng: np.random.Generator) -> np.ndarray:
    """Bounded polynomial mutation of X (N, D), each variable with probability p_m.

    Deb's reference implementation (the "highly disruptive" form that accounts for the
    distance to the bounds), followed by a clip against rounding.
    """
    mut = (rng.random(X.shape) < p_m) & (upper > lower)[None, :]
    u = rng.random(X.shape)
    span = np.where(upper > lower, upper - lower, 1.0)
    d1 = (X - lower) / span
    d2 = (upper - X) / span
    mpow = 1.0 / (eta + 1.0)
    with np.errstate(invalid="ignore"):
        lo_val = 2.0 * u + (1.0 - 2.0 * u) * power(np.clip(1.0 - d1, 0.0, None), eta + 1.0)
        hi_val = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * power(np.clip(1.0 - d2, 0.0, None), eta + 1.0)
        dq = np.where(u <= 0.5, power(np.maximum(lo_val, 0.0), mpow) - 1.0,
                      1.0 - power(np.maximum(hi_val, 0.0), mpow))
    Y = np.clip(X + dq * span, lower, upper)
    return np.where(mut, Y, X)


def offspring(pop: Population, rank: np.ndarray, crowd: np.ndarray, lower: np.ndarray, upper: np.ndarray,
              s: NSGA2Settings, rng: np.random.Generator) -> np.ndarray:
    """NP children (NP, D): tournament, SBX on consecutive winner pairs, polynomial mutation."""
    n_pairs = (s.NP + 1) // 2
    if s.constraint_handling == CONSTRAINT_HANDLING.feasibility_rules:
        parents = rules_tournament(pop, 2 * n_pairs, rng)
    else:
        parents = tournament(rank, crowd, 2 * n_pairs, rng)
    P1, P2 = pop.X[parents[0::2]], pop.X[parents[1::2]]
    C1, C2 = sbx(P1, P2, lower, upper, s.eta_c, s.p_c, s.p_var, rng)
    C = np.empty((2 * n_pairs, pop.X.shape[1]))
    C[0::2], C[1::2] = C1, C2
    C = C[: s.NP]  # odd NP: the last pair's second child is dropped
    p_m = 1.0 / pop.X.shape[1] if s.p_m is None else s.p_m
    return polynomial_mutation(C, lower, upper, s.eta_m, p_m, rng)


def nsga2_optimise(problem: Problem, pop: Population, archive: Population | None,
                   rng: np.random.Generator, s: NSGA2Settings) -> tuple[Population, Population | None]:
    """Run G_max NSGA-II generations from the evaluated population ``pop`` (NP members).

    Uses NP evaluations per generation. When ``archive`` is not None, every generation's
    population is folded into it (feasible non-dominated members only).
    """
    lower, upper = np.asarray(problem.lower, float), np.asarray(problem.upper, float)
    # Initial ranking; pop may be larger or smaller than NP only if the caller wants it.
    rank, crowd = rank_and_crowding(pop, s.engine)
    for _ in range(s.G_max):
        U = offspring(pop, rank, crowd, lower, upper, s, rng)
        child = evaluate_population(problem, U, s.violation_measure)
        pop, rank, crowd = survive(Population.concat(pop, child), s.NP, rng, s.engine)
        if archive is not None:
            archive = update_archive(archive, pop)
    return pop, archive

