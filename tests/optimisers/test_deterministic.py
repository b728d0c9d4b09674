"""Every population optimiser, run twice from the same seed, gives bit-identical output; a
different seed gives a different output (so the check can fail). pymoo's test_deterministic_moo
in spirit: one file, every algorithm.

Goal attainment (SLSQP) draws no random numbers and is covered by the CVT experiment tests.
"""
from __future__ import annotations

import numpy as np
import pytest

from motorde.core.problem import Population, evaluate_population
from motorde.optimisers.de_variants import VARIANTS
from motorde.optimisers.mde import DESettings, mde_optimise
from motorde.optimisers.nsga2 import NSGA2Settings, nsga2_optimise
from motorde.optimisers.pso import PSOSettings, pso_optimise
from motorde.problems.benchmarks import make_problem

NP, G = 24, 12


def _mde(variant: str):
    def optimise(problem, pop, archive, rng):
        s = DESettings(variant=variant, F=0.5, K=0.4, CR=0.9, NP=NP, G_max=G, violation_measure="magnitude")
        return mde_optimise(problem, pop, archive, rng, s)
    return optimise


ALGORITHMS = {f"mde:{v}": _mde(v) for v in VARIANTS}
ALGORITHMS["nsga2"] = lambda problem, pop, archive, rng: nsga2_optimise(
    problem, pop, archive, rng, NSGA2Settings(NP=NP, G_max=G, violation_measure="magnitude"))
ALGORITHMS["pso"] = lambda problem, pop, archive, rng: pso_optimise(
    problem, pop, archive, rng, PSOSettings(NP=NP, G_max=G, violation_measure="magnitude"))


def _run(name: str, seed: int) -> tuple[Population, Population]:
    problem = make_problem("tnk")  # constrained, so the feasibility rules take part
    rng = np.random.default_rng(seed)
    lower, upper = np.asarray(problem.lower, float), np.asarray(problem.upper, float)
    pop = evaluate_population(problem, lower + rng.random((NP, 2)) * (upper - lower), "magnitude")
    return ALGORITHMS[name](problem, pop, Population.empty(2, 2, 2), rng)


@pytest.mark.parametrize("name", sorted(ALGORITHMS))
def test_same_seed_same_result(name):
    (p1, a1), (p2, a2) = _run(name, 7), _run(name, 7)
    for x, y in ((p1.X, p2.X), (p1.J, p2.J), (a1.X, a2.X), (a1.J, a2.J)):
        assert np.array_equal(x, y)
    p3, _ = _run(name, 8)
    assert not np.array_equal(p1.X, p3.X)
