"""Standard two-objective benchmarks with known Pareto fronts, for validating the optimisers.

* ZDT1, ZDT2, ZDT3 (Zitzler, Deb and Thiele 2000), n variables in [0, 1] (30 by default):
  f1 = x1, g = 1 + 9 sum_{i>=2} x_i / (n - 1), f2 = g h(f1, g) with
  h = 1 - sqrt(f1/g) (ZDT1), 1 - (f1/g)^2 (ZDT2), 1 - sqrt(f1/g) - (f1/g) sin(10 pi f1) (ZDT3).
  The Pareto set is x_2..n = 0 (g = 1), so the front is f2 = h(f1, 1), f1 in [0, 1]; for ZDT3
  only the non-dominated pieces of that curve.
* TNK (Tanaka 1995), x in [0, pi]^2, f = (x1, x2),
  g1 = -(x1^2 + x2^2 - 1 - 0.1 cos(16 atan(x1/x2))) <= 0, g2 = (x1-0.5)^2 + (x2-0.5)^2 - 0.5 <= 0.
* SRN (Srinivas and Deb 1994), x in [-20, 20]^2, f1 = 2 + (x1-2)^2 + (x2-1)^2,
  f2 = 9 x1 - (x2-1)^2, g1 = x1^2 + x2^2 - 225 <= 0, g2 = x1 - 3 x2 + 10 <= 0.

Every problem follows :class:`motorde.core.problem.Problem` and is vectorised over the
population. Constraints are ``g <= 0``; each constraint column is its own group.

Fronts (:func:`pareto_front`) are derived, not looked up: a Pareto-optimal point of a
two-variable constrained problem is either an interior Pareto-stationary point or lies on a
boundary curve of the feasible region. We sample each such curve densely in closed form and
keep the feasible, non-dominated points (TNK: the image is the feasible set itself, so its
lower-left boundary; SRN: the stationary line x1 = -2.5, the two constraint boundaries and
the line x2 = 1). For ZDT3 the curve f2 = h(f1, 1) is sampled and filtered the same way.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from motorde.core.problem import Evaluation



def _libm():
    """``kernels.libm`` on first use: it starts numba (~0.5 s of CPU), which a process that only
    plans or reads benchmark runs does not need."""
    from motorde.kernels import libm

    return libm


PROBLEMS = ("zdt1", "zdt2", "zdt3", "tnk", "srn")


@dataclass
class Benchmark:
    """A benchmark problem (Problem protocol). ``n_evaluations`` counts evaluated rows."""

    name: str
    n_var: int
    lower: np.ndarray
    upper: np.ndarray
    n_con: int
    n_obj: int = 2
    n_evaluations: int = 0
    constraint_groups: np.ndarray = field(init=False)
    constraint_scale: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.constraint_groups = np.arange(self.n_con)
        self.constraint_scale = np.ones(self.n_con)

    def evaluate(self, X: np.ndarray) -> Evaluation:
        """X (N, n_var) -> J (N, 2), G (N, n_con)."""
        X = np.atleast_2d(np.asarray(X, float))
        self.n_evaluations += X.shape[0]
        J, G = _EVAL[self.name](X)
        return Evaluation(J, G)


def _zdt_g(X: np.ndarray) -> np.ndarray:
    return 1.0 + 9.0 * X[:, 1:].sum(axis=1) / (X.shape[1] - 1)


def _zdt(h):
    def ev(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        f1 = X[:, 0]
        g = _zdt_g(X)
        return np.column_stack([f1, g * h(f1, g)]), np.empty((X.shape[0], 0))
    return ev


def _h1(f1, g):
    return 1.0 - np.sqrt(f1 / g)


def _h2(f1, g):
    return 1.0 - (f1 / g) ** 2


def _h3(f1, g):
    return 1.0 - np.sqrt(f1 / g) - (f1 / g) * _libm().sin(10.0 * np.pi * f1)


def _tnk(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x1, x2 = X[:, 0], X[:, 1]
    # atan(x1/x2) for x >= 0, written with arctan2 so that x2 = 0 gives pi/2 instead of a warning
    g1 = -(x1 ** 2 + x2 ** 2 - 1.0 - 0.1 * _libm().cos(16.0 * _libm().arctan2(x1, x2)))
    g2 = (x1 - 0.5) ** 2 + (x2 - 0.5) ** 2 - 0.5
    return X[:, :2].copy(), np.column_stack([g1, g2])


def _srn(X: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    x1, x2 = X[:, 0], X[:, 1]
    f1 = 2.0 + (x1 - 2.0) ** 2 + (x2 - 1.0) ** 2
    f2 = 9.0 * x1 - (x2 - 1.0) ** 2
    g1 = x1 ** 2 + x2 ** 2 - 225.0
    g2 = x1 - 3.0 * x2 + 10.0
    return np.column_stack([f1, f2]), np.column_stack([g1, g2])


_EVAL = {"zdt1": _zdt(_h1), "zdt2": _zdt(_h2), "zdt3": _zdt(_h3), "tnk": _tnk, "srn": _srn}


def make_problem(name: str, n_var: int = 30) -> Benchmark:
    """The benchmark ``name``; ``n_var`` applies to the ZDT problems (TNK and SRN have 2)."""
    if name in ("zdt1", "zdt2", "zdt3"):
        if n_var < 2:
            raise ValueError(f"ZDT needs n_var >= 2, got {n_var}")
        return Benchmark(name, n_var, np.zeros(n_var), np.ones(n_var), 0)
    if name == "tnk":
        return Benchmark(name, 2, np.zeros(2), np.full(2, np.pi), 2)
    if name == "srn":
        return Benchmark(name, 2, np.full(2, -20.0), np.full(2, 20.0), 2)
    raise ValueError(f"unknown benchmark {name!r}: allowed {', '.join(PROBLEMS)}")


def _filter_front(F: np.ndarray) -> np.ndarray:
    """Non-dominated rows of F, duplicates removed, sorted by f1. O(N log N) for 2 objectives."""
    F = np.unique(F, axis=0)              # sorted by f1, then f2
    # after sorting by f1 (then f2) a point is non-dominated iff its f2 is below every earlier f2
    best_before = np.r_[np.inf, np.minimum.accumulate(F[:-1, 1])]
    return F[F[:, 1] < best_before]


def _feasible(name: str, X: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    _, G = _EVAL[name](X)
    return (G <= tol).all(axis=1)


def pareto_front(name: str, n_points: int = 2000) -> np.ndarray:
    """A dense sample (K, 2) of the analytic Pareto front of ``name``, sorted by f1.

    ``n_points`` is the sampling density of each generating curve; after removing dominated
    points K may be smaller (ZDT3, TNK, SRN have disconnected or partial fronts).
    """
    if name in ("zdt1", "zdt2"):
        f1 = np.linspace(0.0, 1.0, n_points)
        return np.column_stack([f1, (_h1 if name == "zdt1" else _h2)(f1, 1.0)])
    if name == "zdt3":
        # the curve is sampled 50x finer than requested so that the piece ends are accurate,
        # then thinned back to about n_points
        f1 = np.linspace(0.0, 1.0, 50 * n_points)
        F = _filter_front(np.column_stack([f1, _h3(f1, 1.0)]))
        step = max(1, len(F) // n_points)
        return F[::step]
    if name == "tnk":
        # g1 = 0 in polar form: with theta the polar angle, atan(x1/x2) = pi/2 - theta, so
        # r(theta)^2 = 1 + 0.1 cos(16 (pi/2 - theta)) = 1 + 0.1 cos(16 theta).
        th = np.linspace(0.0, np.pi / 2, 20 * n_points)
        r = np.sqrt(1.0 + 0.1 * _libm().cos(16.0 * th))
        X = np.column_stack([r * _libm().cos(th), r * _libm().sin(th)])
        X = X[_feasible("tnk", X)]
        F = _filter_front(X)
        step = max(1, len(F) // n_points)
        return F[::step]
    if name == "srn":
        t = np.linspace(-20.0, 20.0, 20 * n_points)
        a = np.linspace(0.0, 2.0 * np.pi, 20 * n_points)
        curves = [
            np.column_stack([np.full_like(t, -2.5), t]),       # Pareto-stationary: x1 = -2.5
            np.column_stack([t, np.ones_like(t)]),             # Pareto-stationary: x2 = 1
            np.column_stack([3.0 * t - 10.0, t]),              # g2 = 0
            np.column_stack([15.0 * _libm().cos(a), 15.0 * _libm().sin(a)]),  # g1 = 0
        ]
        X = np.concatenate(curves)
        on_line = np.zeros(len(X), bool)
        on_line[: len(t)] = True
        keep = _feasible("srn", X) & (np.abs(X) <= 20.0).all(axis=1)
        X, on_line = X[keep], on_line[keep]
        F = _srn(X)[0]
        # On x1 = -2.5, f2 = -f1 - 0.25 exactly. A point of another curve above that line and
        # within its f1 range is dominated by the continuous line, but may fall in a gap
        # between two line samples; drop it so sampling gaps do not create false front points.
        f1_line = F[on_line, 0]
        above = (~on_line & (F[:, 0] >= f1_line.min()) & (F[:, 0] <= f1_line.max())
                 & (F[:, 1] > -F[:, 0] - 0.25))
        F = _filter_front(F[~above])
        step = max(1, len(F) // n_points)
        return F[::step]
    raise ValueError(f"unknown benchmark {name!r}: allowed {', '.join(PROBLEMS)}")


def reference_point(name: str) -> np.ndarray:
    """Hypervolume reference point (2,): the front's nadir + 10 % of its range, per objective.

    For ZDT1/ZDT2 this is the customary (1.1, 1.1).
    """
    F = pareto_front(name)
    ideal, nadir = F.min(axis=0), F.max(axis=0)
    return nadir + 0.1 * (nadir - ideal)
