"""Cross-check against pymoo (test-only reference): NSGA-II quality and the indicators.

* On ZDT1-3 (30 variables) at 5,000 and 25,000 evaluations, the median hypervolume over 10
  seeds of our NSGA-II's final non-dominated set is within 3 % of pymoo's NSGA-II configured
  as Deb et al. 2002: the same operators (SBX eta_c = 20, p_c = 0.9, per-variable 0.5;
  polynomial mutation eta_m = 20, p_m = 1/D on every child), NP = 100, the crowded-comparison
  tournament (rank, then crowding: pymoo's ``comp_by_rank_and_crowding``) and no duplicate
  elimination (so both spend exactly NP evaluations per generation on new children).
* Exception, ZDT2 at 5,000 evaluations: about a third of the runs of *either* implementation
  end with hypervolume 0 (the population has not reached the reference box), so the median of
  10 runs moves by ~15 % between seed sets of the same implementation. That case uses 30
  seeds, where the median sits in the dense part of the distribution (docs/reproduction-exp4.md).
* Our exact hypervolume and IGD equal pymoo's HV and IGD on the same point sets to 1e-9.

pymoo's side of the NSGA-II cases costs ~5x ours (40 s of CPU, a fifth of the suite), so its
hypervolumes are stored in data/pymoo_nsga2_hv.csv, written by this module's ``pymoo_run``
(``python tests/optimisers/test_nsga2_pymoo.py``). They are used only when the installed
pymoo is the version that wrote them; with any other pymoo every case runs pymoo live. pymoo's
variation calls np.power, whose loop numpy picks by CPU, so its runs are the same numbers only on
the kind of machine that wrote them (the ISA level and numpy version stored with them): there
test_stored_hypervolumes_are_this_pymoos re-runs seed 0 of each problem and requires the same
numbers. On another kind the stored runs stay what the cases need, samples of the same
algorithm's hypervolume.
"""
from __future__ import annotations

import csv
import sys
from pathlib import Path

import numpy as np
import pytest

pymoo = pytest.importorskip("pymoo")

from pymoo.algorithms.moo.nsga2 import NSGA2  # noqa: E402
from pymoo.core.callback import Callback  # noqa: E402
from pymoo.indicators.hv import HV  # noqa: E402
from pymoo.indicators.igd import IGD  # noqa: E402
from pymoo.operators.crossover.sbx import SBX  # noqa: E402
from pymoo.operators.mutation.pm import PM  # noqa: E402
from pymoo.optimize import minimize  # noqa: E402
from pymoo.problems import get_problem  # noqa: E402

from motorde.core.indicators import hypervolume_2d, igd  # noqa: E402
from motorde.core.problem import evaluate_population  # noqa: E402
from motorde.optimisers.nsga2 import NSGA2Settings, nsga2_optimise  # noqa: E402
from motorde.optimisers.pareto import nondominated_mask  # noqa: E402
from motorde.problems.benchmarks import make_problem, pareto_front, reference_point  # noqa: E402

# The indicator tests compute their own point sets, so xdist may run them anywhere; the NSGA-II
# cases of one problem share an xdist group (one worker), so that they share pymoo's runs (below).
pytestmark = pytest.mark.spread

NP = 100
SEEDS = range(10)
TOLERANCE = 0.03
BUDGETS = (5000, 25000)  # the evaluation counts the NSGA-II cases compare at


def ours_front(name: str, evaluations: int, seed: int) -> np.ndarray:
    """Objectives (K, 2) of our NSGA-II's final non-dominated set."""
    problem = make_problem(name, 30)
    rng = np.random.default_rng(seed)
    pop = evaluate_population(problem, rng.random((NP, 30)), "magnitude")
    s = NSGA2Settings(NP=NP, G_max=evaluations // NP - 1, violation_measure="magnitude")
    pop, _ = nsga2_optimise(problem, pop, None, rng, s)
    return pop.J[nondominated_mask(pop.J)]


class _Snapshots(Callback):
    """pymoo's non-dominated set (K, 2) after each generation that ends at one of ``levels``
    evaluations."""

    def __init__(self, levels):
        super().__init__()
        self.levels, self.fronts = set(levels), {}

    def notify(self, algorithm):
        if algorithm.evaluator.n_eval in self.levels:
            self.fronts[algorithm.evaluator.n_eval] = np.atleast_2d(algorithm.opt.get("F")).copy()


def pymoo_run(name: str, evaluations: int, seed: int, levels=()) -> dict[int, np.ndarray]:
    """pymoo's NSGA-II run to ``evaluations``: its final front (``res.F``) and its fronts after
    ``levels`` (fewer) evaluations, by evaluation count."""
    algorithm = NSGA2(pop_size=NP, crossover=SBX(eta=20, prob=0.9, prob_var=0.5),
                      mutation=PM(eta=20, prob=1.0), eliminate_duplicates=False)
    algorithm.tournament_type = "comp_by_rank_and_crowding"  # Deb et al. 2002's crowded comparison
    snap = _Snapshots(levels)
    res = minimize(get_problem(name, n_var=30), algorithm, ("n_eval", evaluations), seed=seed, verbose=False,
                   callback=snap)
    return {**snap.fronts, evaluations: np.atleast_2d(res.F)}


# pymoo's NSGA-II costs ~5x ours (per-individual Python objects): 1.2 s CPU per 25,000-evaluation
# run. Its front after 5,000 evaluations of a longer run is the front of a run stopped at 5,000
# (same seed, same draws; test_a_snapshot_is_the_run_stopped_there), so each (problem, seed) is
# run once per worker, to the largest budget that a selected case asks of it.
_PYMOO: dict[tuple[str, int], dict[int, np.ndarray]] = {}


@pytest.fixture(scope="module")
def budget(request) -> dict[tuple[str, int], int]:
    """(problem, seed) -> the most evaluations that a selected case of this module compares at
    (the ``pymoo_case`` marks; `make test-fast` deselects the slow ones)."""
    out: dict[tuple[str, int], int] = {}
    for item in request.session.items:
        marker = item.get_closest_marker("pymoo_case") if getattr(item, "module", None) is request.module else None
        if marker is not None:
            name, evaluations, seeds = marker.args
            for s in seeds:
                out[(name, s)] = max(out.get((name, s), 0), evaluations)
    return out


def pymoo_front(name: str, evaluations: int, seed: int, budget: dict) -> np.ndarray:
    fronts = _PYMOO.setdefault((name, seed), {})
    if evaluations not in fronts:
        to = max(evaluations, budget.get((name, seed), 0))
        fronts.update(pymoo_run(name, to, seed, [b for b in BUDGETS if b < to]))
    return fronts[evaluations]


DATA = Path(__file__).resolve().parent / "data" / "pymoo_nsga2_hv.csv"
FIELDS = ("problem", "evaluations", "seed", "hv", "pymoo", "numpy", "cpu_isa")


def _stored() -> dict[tuple[str, int, int], float]:
    """(problem, evaluations, seed) -> pymoo's hypervolume from DATA; empty unless every row was
    written by the installed pymoo version."""
    if not DATA.is_file():
        return {}
    with DATA.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    if not rows or any(r["pymoo"] != pymoo.__version__ for r in rows):
        return {}
    return {(r["problem"], int(r["evaluations"]), int(r["seed"])): float(r["hv"]) for r in rows}


STORED = _stored()


def _written_here() -> bool:
    """Whether DATA was written on this kind of machine: this numpy, this ISA level."""
    from motorde.core.machine import cpu_isa

    with DATA.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    return all(r.get("numpy") == np.__version__ and r.get("cpu_isa") == cpu_isa() for r in rows)


def pymoo_hv(name: str, evaluations: int, seed: int, budget: dict) -> float:
    stored = STORED.get((name, evaluations, seed))
    if stored is not None:
        return stored
    return hypervolume_2d(pymoo_front(name, evaluations, seed, budget), reference_point(name))


def _check(budget: dict, name: str, evaluations: int, seeds=SEEDS) -> None:
    ref = reference_point(name)
    ours = float(np.median([hypervolume_2d(ours_front(name, evaluations, s), ref) for s in seeds]))
    theirs = float(np.median([pymoo_hv(name, evaluations, s, budget) for s in seeds]))
    assert abs(ours - theirs) <= TOLERANCE * theirs, (name, evaluations, ours, theirs)


def _group(name: str):
    return pytest.mark.xdist_group(f"pymoo_{name}")


def _case(name: str, evaluations: int, seeds=SEEDS) -> list:
    """One NSGA-II case's marks: its problem's xdist group and what it asks of pymoo."""
    return [_group(name), pytest.mark.pymoo_case(name, evaluations, seeds)]


@pytest.mark.parametrize("name", [pytest.param(n, marks=_case(n, 5000)) for n in ("zdt1", "zdt3")])
def test_nsga2_matches_pymoo_at_5000_evaluations(name, budget):
    _check(budget, name, 5000)


@pytest.mark.slow
@_group("zdt2")
@pytest.mark.pymoo_case("zdt2", 5000, range(30))
def test_nsga2_matches_pymoo_on_zdt2_at_5000_evaluations_30_seeds(budget):
    _check(budget, "zdt2", 5000, range(30))


@pytest.mark.slow
@pytest.mark.parametrize("name", [pytest.param(n, marks=_case(n, 25000)) for n in ("zdt1", "zdt2", "zdt3")])
def test_nsga2_matches_pymoo_at_25000_evaluations(name, budget):
    _check(budget, name, 25000)


@pytest.mark.slow
@pytest.mark.parametrize("name", [pytest.param(n, marks=_group(n)) for n in ("zdt1", "zdt2", "zdt3")])
def test_a_snapshot_is_the_run_stopped_there(name, budget):
    """The sharing above is sound: seed 0's front at 5,000 evaluations as the cases get it (a
    snapshot of a longer run whenever a selected case runs seed 0 further) equals a pymoo run
    stopped at 5,000."""
    assert np.array_equal(pymoo_front(name, 5000, 0, budget), pymoo_run(name, 5000, 0)[5000])


@pytest.mark.slow
@pytest.mark.parametrize("name", [pytest.param(n, marks=_case(n, 25000, [0])) for n in ("zdt1", "zdt2", "zdt3")])
def test_stored_hypervolumes_are_this_pymoos(name, budget):
    """The stored numbers are what the installed pymoo gives: seed 0, run live, at both budgets."""
    if not STORED:
        pytest.skip(f"{DATA.name} was written by another pymoo than {pymoo.__version__}: every case ran pymoo live")
    if not _written_here():
        pytest.skip(f"{DATA.name} was written on another kind of machine (numpy version, ISA level): its runs are "
                    "samples of the same algorithm, not this machine's numbers")
    ref = reference_point(name)
    for evaluations in BUDGETS:
        live = hypervolume_2d(pymoo_front(name, evaluations, 0, budget), ref)
        assert live == pytest.approx(STORED[(name, evaluations, 0)], rel=1e-12, abs=0.0), (name, evaluations)


def write_stored() -> None:
    """DATA for every (problem, budget, seed) the NSGA-II cases above compare at."""
    from motorde.core.machine import cpu_isa

    rows = []
    for name in ("zdt1", "zdt2", "zdt3"):
        ref = reference_point(name)
        seeds = range(30) if name == "zdt2" else SEEDS
        for seed in seeds:
            to = max(BUDGETS) if seed in SEEDS else min(BUDGETS)  # zdt2's extra seeds: the 5,000 case only
            fronts = pymoo_run(name, to, seed, [b for b in BUDGETS if b < to])
            rows += [{"problem": name, "evaluations": e, "seed": seed, "hv": repr(hypervolume_2d(F, ref)),
                      "pymoo": pymoo.__version__, "numpy": np.__version__, "cpu_isa": cpu_isa()}
                     for e, F in sorted(fronts.items())]
    DATA.parent.mkdir(exist_ok=True)
    with DATA.open("w", newline="") as fh:
        w = csv.DictWriter(fh, FIELDS, lineterminator="\n")
        w.writeheader()
        w.writerows(rows)
    print(f"wrote {len(rows)} rows to {DATA}", file=sys.stderr)


def _point_sets():
    rng = np.random.default_rng(12345)
    sets = []
    for name in ("zdt1", "zdt3", "tnk", "srn"):
        F = pareto_front(name, 500)
        lo, hi = F.min(axis=0), F.max(axis=0)
        # noisy, partly dominated, partly outside-the-reference-box points around the front
        P = F[rng.choice(len(F), 60)] + rng.normal(0, 0.05, (60, 2)) * (hi - lo)
        P = np.concatenate([P, lo + rng.random((40, 2)) * 1.3 * (hi - lo)])
        sets.append(pytest.param(name, P, F, id=name))
    return sets


@pytest.mark.parametrize("name,P,F", _point_sets())
def test_hypervolume_equals_pymoo(name, P, F):
    ref = reference_point(name)
    assert hypervolume_2d(P, ref) == pytest.approx(HV(ref_point=ref)(P), abs=1e-9, rel=1e-12)


@pytest.mark.parametrize("name,P,F", _point_sets())
def test_igd_equals_pymoo(name, P, F):
    assert igd(P, F) == pytest.approx(IGD(F)(P), abs=1e-9, rel=1e-12)


if __name__ == "__main__":
    write_stored()
