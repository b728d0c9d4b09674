"""The CVT paper's experiments as a runner family: goal attainment (Tables I-II) and MDE (III-IV).

Algorithms (``algorithms:`` entries):
  {name: goal_attainment, protocols: [table_II, single_objective, warm_start, random], n_random: 10}
      each protocol expands to one variant per SQP start (deterministic: seed 0 only);
  {name: mde}  DE/rand/1/bin of Fig. 3 (variant "rand/1/bin"), one run per seed.

Rows: goal attainment -> start, weights, converged, iterations, wall_seconds, phi1, phi2, the
design (N, m, h, e_max, Kp, KI) and diagnostics; MDE -> n_nondominated, hypervolume, CR,
wall_seconds. The runner puts experiment/algorithm/variant/seed first, provenance last.
"""
from __future__ import annotations

import json
import math
import time
from functools import lru_cache
from importlib import resources

import numpy as np
import yaml

from motorde.core.errors import ConfigError
from motorde.core.indicators import hypervolume_2d
from motorde.core.problem import Population, evaluate_population
from motorde.core.schema import Field, algorithm_entries
from motorde.core.seeding import STREAM_INIT, run_generator
from motorde.optimisers.archive import update_archive
from motorde.optimisers.de_variants import BOUNDS_HANDLING, INDEX_SAMPLERS
from motorde.optimisers.goal_attainment import (GRADIENTS, OBJECTIVE_SPACE, ODE_FAILURE, SCALING, SQPSettings,
                                                goal_attainment, single_objective)
from motorde.optimisers.mde import DESettings, mde_optimise
from motorde.optimisers.selection import TIE_RULES
from motorde.plants.cvt import CVTParams
from motorde.problems.cvt import CVTProblem, constraints

DESIGN_COLUMNS = ("N", "m", "h", "e_max", "Kp", "KI")
PROTOCOLS = ("table_II", "single_objective", "warm_start", "random")
ALGORITHMS = ("goal_attainment", "mde")


def _vec(n: int, doc: str, default, low=None) -> Field:
    return Field(list, default, doc, item=Field(float, 0.0, low=low), length=n)


def _pos(doc: str, default: float, high=None) -> Field:
    return Field(float, default, doc, low=0.0, low_open=True, high=high)


# Options added after the committed results: at their default they stay out of the run key,
# so adding them recomputes nothing (config.hashed_settings).
LATE_OPTIONS = ("goal_attainment.ode_failure", "goal_attainment.gradients", "goal_attainment.scaling",
                "goal_attainment.max_evaluations", "goal_attainment.objective_space", "goal_attainment.box_bounds",
                "optimiser.index_sampler")
# ... left out at the value the committed runs had where that is not today's default (issue 26)
LATE_OPTION_VALUES = {"optimiser.index_sampler": "argsort"}

SCHEMA = {
    "plant": {
        "dt": _pos("Integrator step h (s); exponential integrator, checked against Radau "
                   "(docs/reproduction-cvt.md).", 2.0e-3, high=0.01),
        "t_final": _pos("Horizon of Phi1, Phi2 (s), CVT eq. (15).", 10.0),
        "x_ref": Field(float, 3.2, "Speed reference x_ref (rad/s), Sec. 3.1."),
        "x0": _vec(4, "Initial state [x1, x2, x3, x4], Sec. 3.1.", [7.5, 0.0, 0.0, 0.0]),
    },
    "model": {
        "rho": Field(float, 1000.0, "Material density rho (kg/m^3), calibrated (reading note 1).",
                     low=100.0, high=20000.0),
        "r_c": Field(float, 0.2005, "Rotor radius r_c (m), calibrated; enters J2 (CVT eq. 19) and g8.",
                     low=0.0, low_open=True, high=2.0),
        "r_s": Field(float, 0.05, "Bearing radius r_s (m), calibrated; enters J2 (CVT eq. 19).",
                     low=0.0, high=1.0),
        "J_eq": Field(float, 1.0e-8, "Combined J_eq = J_c2 + M r_p^2 + n^2 J_c1 (kg m^2); "
                      "not identifiable from Phi (docs).", low=0.0, high=1.0),
        "mu": Field(float, 0.3, "Sliding friction mu of CVT eq. (8); eta(t) enters as in CVT eq. (5) "
                    "(mu = 0: CVT eq. 16 literally).", low=0.0, high=1.0),
        "phi2_half": Field(bool, True, "Phi2 = 1/2 int u^2 (CVT eq. 11) instead of int u^2 (CVT eq. 15)."),
        "r_dynamics": Field(str, "design", "r in A and CVT eq. (16): design (m N / 2) or fixed (0.0254 m).",
                            choices=("design", "fixed")),
    },
    "bounds": {
        "lower": _vec(6, "Box lower bound of [N, m, h, e_max, Kp, KI] (not in the paper).",
                      [12.0, 0.0015, 0.02, 0.02, 5.0, 0.01]),
        "upper": _vec(6, "Box upper bound of [N, m, h, e_max, Kp, KI].",
                      [40.0, 0.0025, 0.03, 0.1, 10.0, 1.0]),
    },
    "W": _vec(2, "Normalisation W of CVT eq. (15) used by goal attainment.", [0.4397, 563.3585], low=0.0),
    "goal_attainment": {
        "maxiter": Field(int, 100, "SLSQP iteration limit (reaching it = diverged).", low=1, high=10000),
        "ftol": _pos("SLSQP ftol.", 1e-8),
        "tol_feas": _pos("Feasibility tolerance of 'converged' (scaled g and goal constraints).", 1e-6),
        "goals": _vec(2, "Goals Phi^d, CVT eq. (25), in the units of objective_space.", [1.0, 1.0]),
        # SQP readings of a 2007 run (docs/reproduction-cvt.md, "SQP readings"; overlays in
        # configs/readings/cvt-*.yaml)
        "ode_failure": Field(str, "penalise", "An iterate whose simulation is not finite: penalise (large "
                             "constraint value, zero gradient; SLSQP backs off) or diverge (the run ends there "
                             "as diverged, the paper's 'no result').", choices=ODE_FAILURE),
        "gradients": Field(str, "sensitivity", "dPhi/dp from the sensitivity equations, CVT eqs. (28)-(29), which ignore "
                           "the theta_R jumps, or forward finite differences (Matlab's step rule), which see "
                           "them.", choices=GRADIENTS),
        "scaling": Field(str, "box", "Variables SLSQP works on: box (v = (p - lower)/(upper - lower)) or none "
                         "(p itself, as an unscaled 2007 call).", choices=SCALING),
        "max_evaluations": Field(int, None, "Limit on objective evaluations, finite differences included "
                                 "(Matlab's MaxFunEvals, default 100 x 6 = 600); reaching it = diverged. "
                                 "null: no limit.", low=1, high=10_000_000, nullable=True),
        "box_bounds": Field(bool, True, "The design box (bounds:) as SQP bounds; false: only g1..g9 bound the "
                            "iterates (the paper states no box). The start is clipped to the box either way."),
        "objective_space": Field(str, "normalised", "Goal constraints of CVT eq. (25) on Phi/W with Phi^d = "
                                 "[1, 1] (normalised, Sec. 3), or on the raw Phi with Phi^d = [1, 1] as CVT "
                                 "eq. (25) prints them (printed).", choices=OBJECTIVE_SPACE),
    },
    "optimiser": {
        "NP": Field(int, 200, "Population size, Sec. 4.3.", low=4, high=100000),
        "G_max": Field(int, 100, "Generations, Sec. 4.3.", low=1, high=100000),
        "F_range": _vec(2, "F drawn per generation uniformly in this range, Sec. 4.3.", [0.3, 0.9], low=0.0),
        "CR_range": _vec(2, "CR drawn per run uniformly in this range, Sec. 4.3.", [0.8, 1.0], low=0.0),
        "tie_rule": Field(str, "parent", "Non-dominated tie: parent (Fig. 3) or coin (DC-motor paper).",
                          choices=TIE_RULES),
        "bounds_handling": Field(str, "reflect", "Trial vectors outside the box (not in the paper).",
                                 choices=BOUNDS_HANDLING),
        "violation_measure": Field(str, "magnitude", "Sum of scaled positive g (Sec. 4.2) or count.",
                                   choices=("magnitude", "count")),
        "index_sampler": Field(str, "sequential", "DE distinct indices: sequential (k draws per member) or "
                               "argsort (an NP x NP block of uniforms, the stream before issue 26).",
                               choices=INDEX_SAMPLERS),
    },
    "hypervolume_ref": _vec(2, "Reference point [Phi1, Phi2] (raw) of the hypervolume.", [1.3, 1400.0]),
}


@lru_cache(maxsize=1)
def published() -> dict:
    """The paper's Tables I-IV (motorde/problems/data/cvt_tables.yaml)."""
    text = resources.files("motorde.problems.data").joinpath("cvt_tables.yaml").read_text()
    return yaml.safe_load(text)


def warm_start_designs() -> list[tuple[str, list[float]]]:
    """Ten Table IV designs: five at the extremes (3 lowest-Phi1, 2 highest) and five in the middle.

    The paper does not list which ten it took; Table IV *is* its MDE front, so its designs are
    the MDE solutions the experiment started from (docs/reproduction-cvt.md).
    """
    rows = published()["table_IV"]
    order = np.argsort([r["phi"][0] for r in rows], kind="stable")
    mid = len(order) // 2
    picks = [("extreme", i) for i in (*order[:3], *order[-2:])] + [("middle", i) for i in order[mid - 2: mid + 3]]
    return [(f"{kind}{k:02d}_row{int(i) + 1:02d}", rows[int(i)]["p"]) for k, (kind, i) in enumerate(picks)]


def _ga_variants(protocol: str, n_random: int) -> list[dict]:
    pub = published()
    if protocol == "table_II":
        return [{"name": f"table_II/run{r['run']:02d}", "objective": "goal", "start": r["start"],
                 "weights": r["weights"]} for r in pub["table_II"]]
    if protocol == "single_objective":
        p1, p2 = pub["table_I"][0]["p"], pub["table_I"][1]["p"]
        return [{"name": f"single/{obj}_from_{lab}", "objective": obj, "start": st, "weights": None}
                for obj in ("phi1", "phi2") for lab, st in (("p1", p1), ("p2", p2))]
    if protocol == "warm_start":
        return [{"name": f"warm/{lab}", "objective": "goal", "start": p, "weights": [0.5, 0.5]}
                for lab, p in warm_start_designs()]
    return [{"name": f"random/{k:03d}", "objective": "goal", "start": None, "random_index": k,
             "weights": [0.5, 0.5]} for k in range(n_random)]


def _allowed_algorithm_keys(name: str) -> set[str]:
    # params and variants: only as resolved_config.yaml writes them (checked against what is built)
    return ({"name", "protocols", "n_random"} if name == "goal_attainment" else {"name"}) | {"params", "variants"}


def resolve_algorithms(entries: list) -> list[dict]:
    out = []
    for path, name, entry in algorithm_entries(entries, ALGORITHMS, _allowed_algorithm_keys):
        given = entry.get("params")
        if name == "goal_attainment":
            if isinstance(given, dict) and "protocols" not in entry and "n_random" not in entry:
                entry = {**entry, **{k: v for k, v in given.items() if k in ("protocols", "n_random")}}
            protocols = entry.get("protocols", ["table_II"])
            if not isinstance(protocols, list) or not protocols:
                raise ConfigError(f"{path}.protocols", protocols, "a non-empty list of " + ", ".join(PROTOCOLS))
            for k, protocol in enumerate(protocols):
                if protocol not in PROTOCOLS:
                    raise ConfigError(f"{path}.protocols[{k}]", protocol, "one of " + ", ".join(PROTOCOLS))
            if len(set(protocols)) != len(protocols):
                raise ConfigError(f"{path}.protocols", protocols, "each protocol at most once")
            n_random = entry.get("n_random", 10)
            if not isinstance(n_random, int) or isinstance(n_random, bool) or not 1 <= n_random <= 10000:
                raise ConfigError(f"{path}.n_random", n_random, "an integer in [1, 10000]")
            out.append({"name": name, "params": {"protocols": protocols, "n_random": n_random},
                        "variants": [v for pr in protocols for v in _ga_variants(pr, n_random)]})
        else:
            out.append({"name": name, "params": {}, "variants": [{"name": "rand/1/bin"}]})
        from motorde.runner.limits import check_resolved_copy
        check_resolved_copy(f"{path}.params", given, out[-1]["params"])
        check_resolved_copy(f"{path}.variants", entry.get("variants"), out[-1]["variants"])
    names = [a["name"] for a in out]
    if len(set(names)) != len(names):
        raise ConfigError("algorithms", names, "each algorithm at most once (list goal-attainment protocols "
                          "under one entry's protocols:)")
    return out


def check(cfg: dict) -> None:
    lo, hi = cfg["bounds"]["lower"], cfg["bounds"]["upper"]
    for j, (a, b) in enumerate(zip(lo, hi)):
        if not a < b:
            raise ConfigError(f"bounds.upper[{j}]", b, f"a value > bounds.lower[{j}] = {a:g}")
        if not math.isfinite(b - a):  # the DE's differences would overflow
            raise ConfigError(f"bounds.upper[{j}]", b, f"a value whose distance to bounds.lower[{j}] is finite")
    for key in ("F_range", "CR_range"):
        a, b = cfg["optimiser"][key]
        if not a <= b:
            raise ConfigError(f"optimiser.{key}", [a, b], "[low, high] with low <= high")
    if not 0.0 < cfg["optimiser"]["F_range"][1] <= 2.0:
        raise ConfigError("optimiser.F_range", cfg["optimiser"]["F_range"], "values in (0, 2]")
    if cfg["optimiser"]["CR_range"][1] > 1.0:
        raise ConfigError("optimiser.CR_range", cfg["optimiser"]["CR_range"], "values in [0, 1]")
    if cfg["plant"]["t_final"] < 10 * cfg["plant"]["dt"]:
        raise ConfigError("plant.dt", cfg["plant"]["dt"], "at most t_final / 10")
    from motorde.runner.limits import check_time_grid
    check_time_grid(cfg["plant"]["dt"], cfg["plant"]["t_final"])


def deterministic(cfg: dict, algorithm: str) -> bool:
    """SQP runs use no random numbers (random starts draw from their own index)."""
    return algorithm == "goal_attainment"


def params_from_cfg(cfg: dict) -> CVTParams:
    pl, mo = cfg["plant"], cfg["model"]
    return CVTParams(dt=pl["dt"], t_final=pl["t_final"], x_ref=pl["x_ref"], x0=tuple(pl["x0"]),
                     rho=mo["rho"], r_c=mo["r_c"], r_s=mo["r_s"], J_eq=mo["J_eq"], mu=mo["mu"],
                     phi2_half=mo["phi2_half"], r_dynamics=mo["r_dynamics"])


def make_problem(cfg: dict, normalised: bool = False) -> CVTProblem:
    return CVTProblem(params_from_cfg(cfg), np.array(cfg["bounds"]["lower"]), np.array(cfg["bounds"]["upper"]),
                      W=np.array(cfg["W"]), normalised=normalised)


def random_feasible_start(problem: CVTProblem, rng: np.random.Generator, max_tries: int = 100000) -> np.ndarray:
    """Uniform in the box, rejected until g1..g9 hold (the g's are cheap, no simulation)."""
    for _ in range(max_tries // 1000):
        X = problem.lower + rng.random((1000, 6)) * (problem.upper - problem.lower)
        ok = np.flatnonzero((constraints(X, problem.params.r_c) <= 0).all(axis=1))
        if ok.size:
            return X[ok[0]]
    raise RuntimeError("no feasible start found in the box")


def _design(p: np.ndarray, prefix: str = "") -> dict:
    return {prefix + k: float(v) for k, v in zip(DESIGN_COLUMNS, p)}


def sqp_settings(cfg: dict) -> SQPSettings:
    ga = cfg["goal_attainment"]
    return SQPSettings(maxiter=ga["maxiter"], ftol=ga["ftol"], tol_feas=ga["tol_feas"],
                       ode_failure=ga.get("ode_failure", "penalise"), gradients=ga.get("gradients", "sensitivity"),
                       scaling=ga.get("scaling", "box"), max_evaluations=ga.get("max_evaluations"),
                       box_bounds=ga.get("box_bounds", True))


def _execute_ga(cfg: dict, variant: dict) -> tuple[dict, dict]:
    t0 = time.perf_counter()
    ga = cfg["goal_attainment"]
    # "printed": CVT eq. (25) on the raw Phi (goals [1, 1] un-normalised); random starts and the
    # single-objective optima do not depend on it
    printed = ga.get("objective_space", "normalised") == "printed" and variant["objective"] == "goal"
    problem = make_problem(cfg, normalised=not printed)
    settings = sqp_settings(cfg)
    if variant.get("start") is None:
        start = random_feasible_start(problem, run_generator(cfg["base_seed"], variant["random_index"], STREAM_INIT))
    else:
        start = np.asarray(variant["start"], float)
    if variant["objective"] == "goal":
        res = goal_attainment(problem, start, np.asarray(variant["weights"]), np.asarray(ga["goals"]),
                              settings=settings)
    else:
        res = single_objective(problem, start, variant["objective"], settings=settings)
    row = {"start": json.dumps([float(v) for v in start]), "weights": json.dumps(variant["weights"]),
           "objective": variant["objective"], "converged": res.converged, "diverged": not res.converged,
           "iterations": res.iterations, "phi1": float(res.phi[0]), "phi2": float(res.phi[1]),
           **_design(res.p), "lambda": res.lam, "status": res.status, "message": res.message,
           "n_simulations": res.n_simulations, "max_violation": res.max_violation,
           "wall_seconds": time.perf_counter() - t0}
    return row, {"p": res.p, "phi": res.phi, "start": start}


def _execute_mde(cfg: dict, seed: int) -> tuple[dict, dict]:
    t0 = time.perf_counter()
    o = cfg["optimiser"]
    problem = make_problem(cfg)
    rng = run_generator(cfg["base_seed"], seed)
    CR = float(rng.uniform(*o["CR_range"]))  # per run, Sec. 4.3
    X0 = problem.lower + rng.random((o["NP"], 6)) * (problem.upper - problem.lower)
    pop = evaluate_population(problem, X0, o["violation_measure"])
    archive = update_archive(Population.empty(6, 2, 9), pop)
    s = DESettings(variant="rand/1/bin", F=float(np.mean(o["F_range"])), K=0.0, CR=CR, NP=o["NP"],
                   G_max=o["G_max"], tie_rule=o["tie_rule"], survival="pareto",
                   bounds_handling=o["bounds_handling"], violation_measure=o["violation_measure"],
                   F_range=tuple(o["F_range"]), index_sampler=o["index_sampler"])
    pop, archive = mde_optimise(problem, pop, archive, rng, s)
    ref = np.asarray(cfg["hypervolume_ref"])
    row = {"n_nondominated": len(archive), "hypervolume": hypervolume_2d(archive.J, ref), "CR": CR,
           "n_feasible_final": int(pop.feasible.sum()), "n_evaluations": problem.n_evaluations,
           "phi1_min": float(archive.J[:, 0].min()) if len(archive) else float("nan"),
           "phi2_min": float(archive.J[:, 1].min()) if len(archive) else float("nan"),
           "wall_seconds": time.perf_counter() - t0}
    return row, {"front_J": archive.J, "front_X": archive.X, "pop_X": pop.X, "pop_J": pop.J,
                 "pop_feasible": pop.feasible}


def execute(cfg: dict, algorithm: dict, variant: dict, seed: int) -> tuple[dict, dict]:
    if algorithm["name"] == "goal_attainment":
        return _execute_ga(cfg, variant)
    return _execute_mde(cfg, seed)


def resolve_config_defaults(cfg: dict) -> dict:
    """A stored resolved config with any CVT section it lacks filled from SCHEMA's defaults."""
    from motorde.core.schema import resolve

    part = {k: cfg[k] for k in SCHEMA if k in cfg}
    return {**cfg, **resolve(SCHEMA, part)}
