"""The nine mutation/crossover operators of DC eq. 26, looked up by name.

Each operator is a small vectorised function over the ``(NP, D)`` population. Random
choices (distinct indices, crossover masks) are drawn separately so that the algebra can be
tested on hand-computed vectors.

Index convention (paper notation): r1 is the base vector, r2 and r3 the difference
vectors; all distinct and different from the current index i.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

from motorde.core import plugins
from motorde.core.choices import choices
from motorde.core.errors import UserError

# The option lists of this module; a value's position is its code in the numba kernel
# (``kernels.dc.codes.MUT_*``, ``CROSS_*``, ``BH_*``).
MUTATIONS = choices("Mutations", "rand_1 best_1 current_to_rand_1 current_to_best_1 rand_2_dir")
CROSSOVERS = choices("Crossovers", "bin exp none")
BOUNDS_HANDLING = choices("BoundsHandling", "constraint clip reflect resample")
# Attraction vector of current-to-rand/1/bin (reading note 10): x_r3, or x_best as typeset in DC eq. 26
CTR_BIN_BASES = choices("CtrBinBases", "r3 best")
# What "f(w1) < f(w2)" of rand/2/dir means on a constrained two-objective problem (reading note 18;
# docs/reproduction.md lists every reading): ranking, the constrained order of optimiser.ranking
# (feasible first by L_p or J1, infeasible by violation, ties by population index); pareto_crowding,
# the constrained non-dominated rank, then the larger crowding distance; feasibility_rules, the
# pairwise rules of Algorithm 2 (feasible first, smaller violation, then Pareto dominance); draw, no
# order at all (w1..w4 as drawn). In the last three a tie keeps the order of the draw.
DIR_ORDERS = choices("DirOrders", "ranking pareto_crowding feasibility_rules draw")


def _check_k(n_pop: int, k: int) -> None:
    if k > n_pop - 1:
        raise ValueError(f"need NP >= {k + 1} for {k} distinct indices, got NP = {n_pop}")


def distinct_indices_argsort(n_pop: int, k: int, rng: np.random.Generator) -> np.ndarray:
    """(NP, k) indices, distinct within each row and different from the row index: the first k
    of a stable argsort of an (NP, NP) block of uniforms whose diagonal is excluded.

    NP^2 draws per generation (``optimiser.index_sampler: argsort``, the sampler of the results
    committed before issue 26)."""
    _check_k(n_pop, k)
    keys = rng.random((n_pop, n_pop))
    np.fill_diagonal(keys, np.inf)
    return np.argsort(keys, axis=1, kind="stable")[:, :k]


def distinct_indices_sequential(n_pop: int, k: int, rng: np.random.Generator) -> np.ndarray:
    """(NP, k) indices, distinct within each row and different from the row index, k NP draws.

    Column c holds, for every row i, a uniform choice among the NP - 1 - c indices that row has
    not taken yet ({i, r_1 .. r_c} excluded): one ``integers(NP - 1 - c)`` draw u per row, then
    u is stepped over the taken indices in ascending order (u += 1 for each taken t <= u), which
    maps 0 .. NP-2-c onto the untaken indices in order. So (r_1, .., r_k) is a uniformly random
    ordered k-tuple of distinct indices != i, the distribution of Algorithm 1 line 16 (and of the
    argsort sampler), from k draws per row instead of NP. The draws are column by column (all
    rows' r_1, then all rows' r_2, ...); ``optimiser.index_sampler: sequential``, the default.
    """
    _check_k(n_pop, k)
    R = np.empty((n_pop, k), dtype=np.int64)
    taken = np.arange(n_pop, dtype=np.int64)[:, None]  # per row, ascending
    for c in range(k):
        u = rng.integers(n_pop - 1 - c, size=n_pop)
        for t in range(c + 1):
            u += u >= taken[:, t]
        R[:, c] = u
        taken = np.sort(np.concatenate([taken, u[:, None]], axis=1), axis=1)
    return R


# optimiser.index_sampler: how the distinct indices r1 != r2 != r3 (!= r4) != i are drawn; a
# value's position is its code in the numba kernel (``kernels.dc.codes.SAMPLER_*``)
INDEX_SAMPLERS = choices("IndexSamplers", "sequential argsort")
_SAMPLE: dict[str, Callable] = {INDEX_SAMPLERS.sequential: distinct_indices_sequential,
                                INDEX_SAMPLERS.argsort: distinct_indices_argsort}


def distinct_indices(n_pop: int, k: int, rng: np.random.Generator,
                     sampler: str = INDEX_SAMPLERS.sequential) -> np.ndarray:
    """(NP, k) indices, distinct within each row and different from the row index, drawn by
    ``sampler`` (one of INDEX_SAMPLERS)."""
    if sampler not in _SAMPLE:
        raise ValueError(f"index sampler {sampler!r}: allowed {', '.join(INDEX_SAMPLERS)}")
    return _SAMPLE[sampler](n_pop, k, rng)


def binomial_mask(n_pop: int, dim: int, CR: float, rng: np.random.Generator) -> np.ndarray:
    """(NP, D) bool: rand_j < CR or j = j_rand (one guaranteed mutant component)."""
    mask = rng.random((n_pop, dim)) < CR
    j_rand = rng.integers(dim, size=n_pop)
    mask[np.arange(n_pop), j_rand] = True
    return mask


def exponential_mask(n_pop: int, dim: int, CR: float, rng: np.random.Generator) -> np.ndarray:
    """(NP, D) bool, Storn & Price exponential crossover.

    From a random start n, L consecutive components (mod D) come from the mutant, where
    L = 1 + the number of consecutive rand < CR successes, capped at D.
    """
    start = rng.integers(dim, size=n_pop)
    runs = rng.random((n_pop, dim - 1)) < CR
    length = 1 + np.cumprod(runs, axis=1).sum(axis=1)
    offset = (np.arange(dim)[None, :] - start[:, None]) % dim
    return offset < length[:, None]


# --- mutations: (X, R, best, order, F, K) -> V, all (NP, D) -----------------------------

def _rand_1(X, R, best, order, F, K):
    return X[R[:, 0]] + F * (X[R[:, 1]] - X[R[:, 2]])


def _best_1(X, R, best, order, F, K):
    return best[None, :] + F * (X[R[:, 0]] - X[R[:, 1]])


def _current_to_rand_1(X, R, best, order, F, K):
    # u = x_i + K (x_r3 - x_i) + F (x_r1 - x_r2)
    return X + K * (X[R[:, 2]] - X) + F * (X[R[:, 0]] - X[R[:, 1]])


def _current_to_best_1(X, R, best, order, F, K):
    # u = x_i + K (x_best - x_i) + F (x_r1 - x_r2)
    return X + K * (best[None, :] - X) + F * (X[R[:, 0]] - X[R[:, 1]])


def precedence(order) -> Callable:
    """``precedes(q, p)`` (index arrays -> bool array): member q comes strictly before p in
    rand/2/dir's order. ``order``: the rank position of each member (0 = best), or such a
    function already (:func:`motorde.optimisers.mde.dir_precedence`)."""
    if callable(order):
        return order
    return lambda q, p: order[q] < order[p]


def _rand_2_dir(X, R, best, order, F, K):
    # u = w1 + F/2 (w1 - w2 + w3 - w4) with f(w1) < f(w2), f(w3) < f(w4); ``order`` is the
    # rank position (0 = best) of each member, or a precedence function (optimiser.dir_order):
    # a pair is swapped only when its second member strictly precedes its first
    before = precedence(order)
    a, b, c, d = (R[:, k] for k in range(4))
    swap1 = before(b, a)
    w1, w2 = np.where(swap1, b, a), np.where(swap1, a, b)
    swap2 = before(d, c)
    w3, w4 = np.where(swap2, d, c), np.where(swap2, c, d)
    return X[w1] + 0.5 * F * (X[w1] - X[w2] + X[w3] - X[w4])


_MUTATE: dict[str, Callable] = {
    MUTATIONS.rand_1: _rand_1,
    MUTATIONS.best_1: _best_1,
    MUTATIONS.current_to_rand_1: _current_to_rand_1,
    MUTATIONS.current_to_best_1: _current_to_best_1,
    MUTATIONS.rand_2_dir: _rand_2_dir,
}


@dataclass(frozen=True)
class Variant:
    """A DE variant: how many random indices it draws, its mutation and its crossover.

    mutation: one of MUTATIONS (the public name compiled code dispatches on); crossover: one
    of CROSSOVERS.
    """

    name: str
    n_indices: int
    mutation: str
    crossover: str
    uses_best: bool
    uses_K: bool
    uses_order: bool = False

    @property
    def mutate(self) -> Callable:
        """The mutation ``(X, R, best, order, F, K) -> V`` (all (NP, D))."""
        return _MUTATE[self.mutation]


_M, _C = MUTATIONS, CROSSOVERS
VARIANTS: plugins.Registry = plugins.Registry("variant", {
    "rand/1/bin": Variant("rand/1/bin", 3, _M.rand_1, _C.bin, False, False),
    "best/1/bin": Variant("best/1/bin", 2, _M.best_1, _C.bin, True, False),
    "rand/1/exp": Variant("rand/1/exp", 3, _M.rand_1, _C.exp, False, False),
    "best/1/exp": Variant("best/1/exp", 2, _M.best_1, _C.exp, True, False),
    "current-to-best/1/bin": Variant("current-to-best/1/bin", 2, _M.current_to_best_1, _C.bin, True, True),
    "current-to-rand/1/bin": Variant("current-to-rand/1/bin", 3, _M.current_to_rand_1, _C.bin, False, True),
    "current-to-best/1": Variant("current-to-best/1", 2, _M.current_to_best_1, _C.none, True, True),
    "current-to-rand/1": Variant("current-to-rand/1", 3, _M.current_to_rand_1, _C.none, False, True),
    "rand/2/dir": Variant("rand/2/dir", 4, _M.rand_2_dir, _C.none, False, False, uses_order=True),
})


def register_variant(name: str, mutate: Callable, n_indices: int, crossover: str = CROSSOVERS.bin,
                     uses_best: bool = False, uses_K: bool = False, uses_order: bool = False) -> None:
    """Add DE variant ``name`` for algorithm mde (numpy engine only: the compiled loop knows the
    built-in mutations alone; docs/plugins.md, "A DE variant").

    ``mutate(X, R, best, order, F, K) -> V``: X (NP, D) the population, R (NP, n_indices) distinct
    random indices (each row also different from the row index; R[:, 0] is the base vector),
    best (D,) the best member, order (NP,) rank positions (0 = best); V (NP, D) the mutants,
    which ``crossover`` (one of CROSSOVERS) then mixes with X."""
    if not callable(mutate):
        raise UserError(f"DE variant {name!r}: mutate is not callable")
    if not isinstance(n_indices, int) or isinstance(n_indices, bool) or not 1 <= n_indices <= 16:
        raise UserError(f"DE variant {name!r}: n_indices {n_indices!r} is not valid; allowed: an integer in [1, 16]")
    if crossover not in CROSSOVERS:
        raise UserError(f"DE variant {name!r}: crossover {crossover!r} is not valid; allowed: {', '.join(CROSSOVERS)}")
    VARIANTS.register(name, Variant(name, n_indices, name, crossover, uses_best, uses_K, uses_order))
    _MUTATE[name] = mutate


def compiled(name: str) -> bool:
    """True if the compiled kernels know variant ``name`` (motorde's own, not a plugin's)."""
    return name in VARIANTS and VARIANTS[name].mutation in MUTATIONS

# DC eq. 26 typesets current-to-rand/1/bin with x_best (reading note 10); "printed" keeps it.
_PRINTED_CTR_BIN = Variant("current-to-rand/1/bin", 2, _M.current_to_best_1, _C.bin, True, True)


def get_variant(name: str, current_to_rand_bin_base: str = CTR_BIN_BASES.r3) -> Variant:
    if name not in VARIANTS:
        raise ValueError(f"unknown DE variant {name!r}: allowed {', '.join(VARIANTS)}")
    if name == "current-to-rand/1/bin" and current_to_rand_bin_base == CTR_BIN_BASES.best:
        return _PRINTED_CTR_BIN
    return VARIANTS[name]


def min_population(name: str) -> int:
    """Smallest NP for which ``name`` can draw its distinct indices (plus the current one)."""
    return VARIANTS[name].n_indices + 1


def trial_vectors(variant: Variant, X: np.ndarray, order: np.ndarray, F: float, K: float, CR: float,
                  rng: np.random.Generator, index_sampler: str = INDEX_SAMPLERS.sequential,
                  precedes: Callable | None = None) -> np.ndarray:
    """Mutation plus crossover for the whole population: U (NP, D).

    order: (NP,) rank position of each member (0 = best) under the configured ranking, which
    gives x_best and, unless ``precedes`` is given, rand/2/dir's order; index_sampler: how the
    distinct indices are drawn (:func:`distinct_indices`).
    """
    n_pop, dim = X.shape
    R = distinct_indices(n_pop, variant.n_indices, rng, index_sampler)
    best = X[int(np.argmin(order))]
    V = variant.mutate(X, R, best, order if precedes is None else precedes, F, K)
    if variant.crossover == CROSSOVERS.bin:
        return np.where(binomial_mask(n_pop, dim, CR, rng), V, X)
    if variant.crossover == CROSSOVERS.exp:
        return np.where(exponential_mask(n_pop, dim, CR, rng), V, X)
    return V


def repair(U: np.ndarray, lower: np.ndarray, upper: np.ndarray, mode: str,
           rng: np.random.Generator) -> np.ndarray:
    """Apply the bound handling of reading note 5 to trial vectors U (NP, D).

    constraint: leave U as is; g3/g4 count the excursion as a violation (Algorithm 2 sums
    k = 1..4, which only makes sense if the bound constraints can be violated).
    clip: project onto the box. reflect: mirror once about the violated bound, then clip.
    resample: redraw violated components uniformly in the box.
    """
    if mode == BOUNDS_HANDLING.constraint:
        return U
    if mode == BOUNDS_HANDLING.clip:
        return np.clip(U, lower, upper)
    if mode == BOUNDS_HANDLING.reflect:
        R = np.where(U < lower, 2 * lower - U, U)
        R = np.where(R > upper, 2 * upper - R, R)
        return np.clip(R, lower, upper)
    if mode == BOUNDS_HANDLING.resample:
        fresh = lower + rng.random(U.shape) * (upper - lower)
        out = (U < lower) | (U > upper)
        return np.where(out, fresh, U)
    raise ValueError(f"bounds handling {mode!r}: allowed {', '.join(BOUNDS_HANDLING)}")
