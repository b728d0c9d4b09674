"""Benchmark problems: formulas at known points and the analytic fronts."""
from __future__ import annotations

import numpy as np
import pytest

from motorde.optimisers.pareto import dominates
from motorde.problems.benchmarks import PROBLEMS, make_problem, pareto_front, reference_point


@pytest.mark.parametrize("name,h", [("zdt1", lambda f: 1 - np.sqrt(f)), ("zdt2", lambda f: 1 - f ** 2),
                                    ("zdt3", lambda f: 1 - np.sqrt(f) - f * np.sin(10 * np.pi * f))])
def test_zdt_on_pareto_set(name, h):
    # x_2..30 = 0 gives g = 1: the point lies on f2 = h(f1)
    p = make_problem(name)
    X = np.zeros((5, 30))
    X[:, 0] = [0.0, 0.1, 0.25, 0.6, 1.0]
    ev = p.evaluate(X)
    assert ev.J.shape == (5, 2) and ev.G.shape == (5, 0)
    assert np.allclose(ev.J[:, 1], h(X[:, 0]))


def test_zdt1_off_the_pareto_set():
    X = np.full((1, 30), 0.5)
    g = 1 + 9 * 0.5
    J = make_problem("zdt1").evaluate(X).J[0]
    assert J == pytest.approx([0.5, g * (1 - np.sqrt(0.5 / g))])


def test_tnk_and_srn_constraints_at_known_points():
    tnk = make_problem("tnk")
    G = tnk.evaluate(np.array([[1.0, 0.5], [0.2, 0.2]])).G
    # (1, 0.5): x1^2+x2^2 = 1.25 > 1 + 0.1 cos(16 atan 2) -> g1 < 0; (x-0.5)^2 sum 0.25 < 0.5 -> g2 < 0
    assert G[0, 0] == pytest.approx(-(1.25 - 1 - 0.1 * np.cos(16 * np.arctan(2.0))))
    assert (G[0] < 0).all() and G[1, 0] > 0
    srn = make_problem("srn")
    ev = srn.evaluate(np.array([[-2.5, 5.0]]))
    assert ev.J[0] == pytest.approx([2 + 4.5 ** 2 + 16, -22.5 - 16])
    assert ev.G[0] == pytest.approx([6.25 + 25 - 225, -2.5 - 15 + 10])


def test_zdt3_front_pieces():
    F = pareto_front("zdt3", 2000)
    # the five disconnected pieces of ZDT3's front (Deb 2001, Table): f1 in
    # [0, 0.0830], [0.1822, 0.2578], [0.4093, 0.4539], [0.6184, 0.6525], [0.8233, 0.8518]
    pieces = [(0, 0.0830), (0.1822, 0.2578), (0.4093, 0.4539), (0.6184, 0.6525), (0.8233, 0.8518)]
    inside = np.zeros(len(F), bool)
    for a, b in pieces:
        inside |= (F[:, 0] >= a - 2e-4) & (F[:, 0] <= b + 2e-4)
    assert inside.all()
    for a, b in pieces:
        sel = F[(F[:, 0] >= a - 2e-4) & (F[:, 0] <= b + 2e-4), 0]
        assert sel.min() == pytest.approx(a, abs=1e-3) and sel.max() == pytest.approx(b, abs=1e-3)


def test_srn_front_contains_the_stationary_line():
    # x1 = -2.5 (Pareto-stationary) with 2.5 <= x2 <= sqrt(225 - 6.25): f2 = -f1 - 0.25
    F = pareto_front("srn", 2000)
    line = (F[:, 0] > 24.6) & (F[:, 0] < 212.3)
    assert np.allclose(F[line, 1], -F[line, 0] - 0.25, atol=1e-6)


@pytest.mark.parametrize("name", ["tnk", "srn"])
def test_no_random_feasible_point_dominates_the_front(name):
    # a sampled front must be non-dominated by everything feasible; 200k random points
    p = make_problem(name)
    rng = np.random.default_rng(0)
    X = p.lower + rng.random((200000, 2)) * (p.upper - p.lower)
    ev = p.evaluate(X)
    J = ev.J[(ev.G <= 0).all(axis=1)]
    F = pareto_front(name, 500)
    # tolerance: the front is sampled, so a random point may fall between two samples
    span = F.max(axis=0) - F.min(axis=0)
    shifted = J + 1e-3 * span
    dominated = np.zeros(len(F), bool)
    for i in range(0, len(shifted), 20000):
        dominated |= dominates(shifted[i:i + 20000, None, :], F[None, :, :]).any(axis=0)
    assert not dominated.any()


@pytest.mark.parametrize("name", ["tnk", "srn"])
def test_front_points_are_feasible_and_nondominated(name):
    F = pareto_front(name, 500)
    assert not dominates(F[:, None, :], F[None, :, :]).any()
    # TNK: f = x, so the front points are decision vectors and must satisfy the constraints
    if name == "tnk":
        G = make_problem("tnk").evaluate(F).G
        assert (G <= 1e-9).all()


@pytest.mark.parametrize("name", PROBLEMS)
def test_reference_point_strictly_dominated_by_front(name):
    F = pareto_front(name)
    assert (F < reference_point(name)).all()


def test_evaluations_are_counted():
    p = make_problem("zdt2", 5)
    p.evaluate(np.zeros((3, 5)))
    p.evaluate(np.zeros((4, 5)))
    assert p.n_evaluations == 7


def test_importing_the_benchmarks_starts_no_numba():
    # issue 26: kernels.libm (and so numba) is imported when a benchmark is evaluated, not when
    # its runs are planned
    import subprocess
    import sys

    code = ("import sys, motorde.problems.benchmarks as b; n = 'numba' in sys.modules; "
            "b.pareto_front('zdt3', 10); print(n, 'numba' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.split() == ["False", "True"]
