"""The problem contract every optimiser works against.

A problem evaluates a whole population at once: ``evaluate(X)`` with ``X`` of shape
``(N, n_var)`` returns objectives ``J`` of shape ``(N, n_obj)`` (minimised) and constraints
``G`` of shape ``(N, n_con)`` with the convention ``g <= 0`` is satisfied.  Constraint
columns belong to *groups* (``constraint_groups``): the DC-motor paper counts four
constraints g1..g4 even though g3/g4 are vectors, so violation *counting* works per group.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

VIOLATION_MEASURES = ("count", "magnitude")


@dataclass
class Evaluation:
    """Objectives and constraints of a population.

    J: (N, n_obj) objective values, minimised.
    G: (N, n_con) constraint values, ``g <= 0`` satisfied.
    """

    J: np.ndarray
    G: np.ndarray


class Problem(Protocol):
    n_var: int
    n_obj: int
    lower: np.ndarray  # (n_var,)
    upper: np.ndarray  # (n_var,)
    constraint_groups: np.ndarray  # (n_con,) int, group id of each constraint column
    constraint_scale: np.ndarray  # (n_con,) float, divisor used by the "magnitude" measure

    def evaluate(self, X: np.ndarray) -> Evaluation: ...


@dataclass
class Population:
    """A population with everything selection needs.

    X: (N, D) decision vectors; J: (N, M) objectives; G: (N, C) constraints;
    violation: (N,) scalar violation (0 for feasible); feasible: (N,) bool.
    """

    X: np.ndarray
    J: np.ndarray
    G: np.ndarray
    violation: np.ndarray
    feasible: np.ndarray

    def __len__(self) -> int:
        return self.X.shape[0]

    def take(self, idx: np.ndarray) -> "Population":
        return Population(self.X[idx], self.J[idx], self.G[idx], self.violation[idx], self.feasible[idx])

    @staticmethod
    def concat(a: "Population", b: "Population") -> "Population":
        return Population(
            np.concatenate([a.X, b.X]),
            np.concatenate([a.J, b.J]),
            np.concatenate([a.G, b.G]),
            np.concatenate([a.violation, b.violation]),
            np.concatenate([a.feasible, b.feasible]),
        )

    @staticmethod
    def empty(n_var: int, n_obj: int, n_con: int) -> "Population":
        return Population(
            np.empty((0, n_var)), np.empty((0, n_obj)), np.empty((0, n_con)),
            np.empty(0), np.empty(0, dtype=bool),
        )


def violation(G: np.ndarray, groups: np.ndarray, measure: str, scale: np.ndarray | None = None,
              J: np.ndarray | None = None) -> np.ndarray:
    """Scalar constraint violation per individual, shape (N,).

    ``count`` is Algorithm 2 line 14 of the DC-motor paper read literally: the number of
    violated constraint *groups* (sum of max(0, sign(g_k))). ``magnitude`` is the usual
    feasibility-rule reading: the sum of positive parts, each column divided by ``scale``
    so that volts and parameter units can be added. A non-finite objective or constraint
    makes the candidate maximally infeasible (all groups violated, infinite magnitude).
    """
    N, C = G.shape
    bad = ~np.isfinite(G).all(axis=1)
    if J is not None:
        bad |= ~np.isfinite(J).all(axis=1)
    Gs = np.where(np.isfinite(G), G, np.inf)
    if measure == "count":
        n_groups = int(groups.max()) + 1 if C else 0
        viol_col = Gs > 0.0
        out = np.zeros(N)
        for k in range(n_groups):  # groups are few (4 for the DC motor); N stays vectorised
            out += viol_col[:, groups == k].any(axis=1)
        out[bad] = float(n_groups) if n_groups else 1.0
        return out
    if measure == "magnitude":
        sc = np.ones(C) if scale is None else scale
        with np.errstate(invalid="ignore"):
            out = (np.maximum(Gs, 0.0) / sc).sum(axis=1) if C else np.zeros(N)
        out[bad] = np.inf
        return out
    raise ValueError(f"violation measure {measure!r}: allowed {VIOLATION_MEASURES}")


def evaluate_population(problem: Problem, X: np.ndarray, measure: str = "count") -> Population:
    """Evaluate ``X`` (N, D) and wrap it with its violation and feasibility."""
    ev = problem.evaluate(X)
    v = violation(ev.G, problem.constraint_groups, measure, problem.constraint_scale, ev.J)
    feas = v == 0.0
    return Population(X, ev.J, ev.G, v, feas)
