"""A single-file on-line optimiser plugin: a (mu + lambda) Gaussian search, registered as
``gauss_search``.

Each generation every member makes one child by a Gaussian step of ``sigma`` times the box
width per coordinate (clipped to the box); the child replaces its parent by the same Pareto and
feasibility rules as MDE's Algorithm 2 (``motorde.child_survives``), and the external memory
takes every generation (``motorde.update_archive``), so the on-line loop's memory, IIP and
decision work with it as with MDE.

Use it with ``--plugin`` (examples/README.md):

    motorde run examples/my_optimiser.yaml --plugin examples/my_optimiser.py --jobs 2
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

import motorde

__version__ = "1.0"


@dataclass(frozen=True)
class GaussSettings:
    # the shared settings every on-line optimiser gets from the config's optimiser: section
    NP: int
    G_max: int
    violation_measure: str = "count"
    engine: str = "numpy"
    # this optimiser's own, set under the algorithm entry's params:
    sigma: float = 0.05
    decay: float = 1.0


def gauss_optimise(problem, pop, archive, rng: np.random.Generator, s: GaussSettings):
    """G_max generations from the evaluated population ``pop``; returns (population, memory)."""
    lower, upper = np.asarray(problem.lower, float), np.asarray(problem.upper, float)
    sigma = s.sigma
    for _ in range(s.G_max):
        step = rng.standard_normal(pop.X.shape) * (sigma * (upper - lower))
        child = motorde.evaluate_population(problem, np.clip(pop.X + step, lower, upper), s.violation_measure)
        pop = motorde.merge(pop, child, motorde.child_survives(pop, child, rng))
        if archive is not None:
            archive = motorde.update_archive(archive, pop)
        sigma *= s.decay
    return pop, archive


motorde.register_optimiser(
    "gauss_search", GaussSettings, gauss_optimise,
    {"sigma": motorde.Field(float, 0.05, "Step size as a fraction of each parameter's box width.",
                            low=0.0, low_open=True, high=1.0),
     "decay": motorde.Field(float, 1.0, "Factor applied to sigma after each generation.",
                            low=0.0, low_open=True, high=1.0)})
