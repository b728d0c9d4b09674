"""Static benchmark family: NSGA-II, PSO and the DE variants on problems with known fronts.

Each run solves one benchmark (ZDT1-3, TNK, SRN; :mod:`motorde.problems.benchmarks`) once
from a uniform random population at a fixed evaluation budget (NP initial + NP per
generation, as in the on-line loop) and scores the result against the analytic front.

Rows: ``variant`` is the problem name for nsga2/pso and ``<problem>:<DE variant>`` for mde
(the runner needs one unique variant name per run); explicit ``problem`` and ``de_variant``
columns are added so tables never have to parse it. Scores:

* ``hypervolume``, ``igd``: of the final archive (feasible non-dominated members of every
  generation, :func:`motorde.optimisers.archive.update_archive`), against the analytic front
  sample and the reference point of :func:`motorde.problems.benchmarks.reference_point`;
* ``hv_ratio``: hypervolume / hypervolume of the analytic front sample (1 = front reached);
* ``hypervolume_population``, ``igd_population``: of the final population's feasible
  non-dominated members (what pymoo reports as a result).
"""
from __future__ import annotations

import time

import numpy as np

from motorde.core.errors import ConfigError
from motorde.core.indicators import hypervolume_2d, igd
from motorde.core.problem import VIOLATION_MEASURES, Population, evaluate_population
from motorde.core.schema import Field, algorithm_entries, resolve
from motorde.core.seeding import STREAM_OPTIMISER, run_generator
from motorde.optimisers import registry
from motorde.optimisers.archive import update_archive
from motorde.optimisers.de_config import de_settings, lp_weights_field, resolve_de_variants
from motorde.optimisers.de_variants import INDEX_SAMPLERS, min_population
from motorde.optimisers.mde import mde_optimise
from motorde.optimisers.pareto import nondominated_mask
from motorde.optimisers.selection import TIE_RULES
from motorde.problems.benchmarks import PROBLEMS, make_problem, pareto_front, reference_point

ALGORITHMS = ("mde", "nsga2", "pso")

# options added after the committed results, left out of run keys at the value those runs had
# (config.hashed_settings): optimiser.index_sampler came with issue 26, before it runs used argsort
LATE_OPTIONS = ("optimiser.index_sampler",)
LATE_OPTION_VALUES = {"optimiser.index_sampler": "argsort"}

SCHEMA = {
    "benchmark": {
        "problems": Field(list, list(PROBLEMS), "Benchmarks to solve (each x every algorithm).",
                          item=Field(str, "zdt1", choices=PROBLEMS),
                          check=lambda v: None if v and len(set(v)) == len(v) else "a non-empty list without repeats"),
        "n_var": Field(int, 30, "Number of variables of the ZDT problems (TNK and SRN have 2).", low=2, high=10000),
        "front_points": Field(int, 1000, "Density of the analytic front sample used by IGD and hv_ratio.",
                              low=10, high=1_000_000),
    },
    "optimiser": {
        "NP": Field(int, 100, "Population / swarm size.", low=5, high=100000),
        "evaluations": Field(int, 10000, "Evaluation budget per run: NP initial + NP per generation, so "
                             "G_max = evaluations / NP - 1.", low=10, high=10**9),
        "violation_measure": Field(str, "magnitude", "Scalar violation of constrained benchmarks (sum of "
                                   "positive parts, or count of violated constraints).", choices=VIOLATION_MEASURES),
        "CR": Field(float, 0.8, "DE crossover rate (as in the DC-motor paper).", low=0.0, high=1.0),
        "ranking": Field(str, "lp", "DE 'best' and rand/2/dir order (reading note 10).", choices=("lp", "j1")),
        "tie_rule": Field(str, "coin", "DE selection between feasible non-dominated parent and child.",
                          choices=TIE_RULES),
        "bounds_handling": Field(str, "reflect", "DE trial vectors outside the box (the benchmarks have no "
                                 "bound constraints, so 'constraint' is not available).",
                                 choices=("clip", "reflect", "resample")),
        "current_to_rand_bin_base": Field(str, "r3", "Attraction vector of current-to-rand/1/bin.",
                                          choices=("r3", "best")),
        "index_sampler": Field(str, "sequential", "DE distinct indices: sequential (k draws per member) or "
                               "argsort (an NP x NP block of uniforms, the stream before issue 26).",
                               choices=INDEX_SAMPLERS),
    },
    "decision": {
        "weights": lp_weights_field("L_p weights of the DE 'lp' ranking."),
        "eta": Field(float, 2.0, "L_p exponent of the DE 'lp' ranking.", low=1.0),
    },
}


def resolve_algorithms(entries: list) -> list[dict]:
    """Validate ``algorithms:``; -> [{name, variants, params}] (variants per problem added by check)."""
    out = []
    keys = {"name", "variants", "params"}
    for path, name, entry in algorithm_entries(entries, ALGORITHMS, lambda n: keys | {"de_variants"} if n == "mde" else keys):
        if name == "mde":
            if "de_variants" in entry:  # the resolved form (resolved_config.yaml): variants are the built ones
                de = resolve_de_variants(entry["de_variants"], path)
                given = entry.get("variants")
            else:
                de, given = resolve_de_variants(entry.get("variants"), path), None
            if entry.get("params"):
                raise ConfigError(f"{path}.params", entry["params"], "no params for algorithm mde")
            out.append({"name": name, "de_variants": de, "variants": [], "params": {}, _GIVEN: (path, given)})
        else:
            params = resolve(registry.ONLINE_OPTIMISERS[name].params_schema, entry.get("params", {}), f"{path}.params")
            out.append({"name": name, "variants": [], "params": params, _GIVEN: (path, entry.get("variants"))})
    return out


_GIVEN = "_given_variants"  # variants written in the config, compared with the built ones by check()


def check(cfg: dict) -> None:
    """Cross-field checks, then one variant per (problem[, DE variant]) in every algorithm.

    The per-problem variants are built here because this is the first point where both the
    algorithms and ``benchmark.problems`` are resolved; rebuilding them is idempotent.
    """
    o = cfg["optimiser"]
    NP, budget = o["NP"], o["evaluations"]
    if budget % NP or budget // NP < 2:
        raise ConfigError("optimiser.evaluations", budget, f"a multiple of optimiser.NP = {NP}, at least {2 * NP}")
    from motorde.runner.limits import check_resolved_copy, check_run_bytes
    n_var = cfg["benchmark"]["n_var"]
    # population, trials, archive and their objectives/constraints: ~8 (NP, n_var + 4) float64 blocks
    check_run_bytes(8.0 * 8 * NP * (n_var + 4), "optimiser.NP", NP, f"8 arrays of NP x (n_var = {n_var}) numbers")
    problems = cfg["benchmark"]["problems"]
    for a, alg in enumerate(cfg["algorithms"]):
        if alg["name"] == "mde":
            for j, v in enumerate(alg["de_variants"]):
                if NP < min_population(v["name"]):
                    raise ConfigError("optimiser.NP", NP, f"at least {min_population(v['name'])} for variant "
                                      f"{v['name']} (algorithms[{a}].variants[{j}])")
            alg["variants"] = [{"name": f"{p}:{v['name']}", "problem": p, "de_variant": v["name"],
                                "F": v["F"], "K": v["K"]} for p in problems for v in alg["de_variants"]]
        else:
            alg["variants"] = [{"name": p, "problem": p} for p in problems]
        path, given = alg.pop(_GIVEN, (f"algorithms[{a}]", None))
        check_resolved_copy(f"{path}.variants", given, alg["variants"])


def deterministic(cfg: dict, algorithm: str) -> bool:
    return False


def _front(pop: Population) -> Population:
    feas = pop.take(np.flatnonzero(pop.feasible))
    return feas.take(np.flatnonzero(nondominated_mask(feas.J)))


def execute(cfg: dict, algorithm: dict, variant: dict, seed: int) -> tuple[dict, dict]:
    """Solve ``variant['problem']`` once with ``algorithm``; score it against the analytic front."""
    t0 = time.perf_counter()
    o = cfg["optimiser"]
    NP = o["NP"]
    G_max = o["evaluations"] // NP - 1
    name = variant["problem"]
    problem = make_problem(name, cfg["benchmark"]["n_var"])
    rng = run_generator(cfg["base_seed"], seed, STREAM_OPTIMISER)
    X0 = problem.lower + rng.random((NP, problem.n_var)) * (problem.upper - problem.lower)
    pop = evaluate_population(problem, X0, o["violation_measure"])
    archive = update_archive(Population.empty(problem.n_var, problem.n_obj, problem.n_con), pop)
    if algorithm["name"] == "mde":
        s = de_settings(o, cfg["decision"], variant["de_variant"], variant["F"], variant["K"], NP=NP, G_max=G_max,
                        survival="pareto")
        pop, archive = mde_optimise(problem, pop, archive, rng, s)
    else:
        opt_cfg = {"optimiser": {"NP": NP, "G_max": G_max, "violation_measure": o["violation_measure"]}}
        optimise = registry.online_optimiser(algorithm["name"], opt_cfg, algorithm["params"])
        pop, archive = optimise(problem, pop, archive, rng)
    front = pareto_front(name, cfg["benchmark"]["front_points"])
    ref = reference_point(name)
    last = _front(pop)
    hv = hypervolume_2d(archive.J, ref)
    row = {
        "problem": name,
        "de_variant": variant.get("de_variant", ""),
        "hypervolume": hv,
        "igd": igd(archive.J, front),
        "hv_ratio": hv / hypervolume_2d(front, ref),
        "hypervolume_population": hypervolume_2d(last.J, ref),
        "igd_population": igd(last.J, front),
        "n_archive": len(archive),
        "n_front_population": len(last),
        "n_evaluations": int(problem.n_evaluations),
        "wall_seconds": time.perf_counter() - t0,
    }
    arrays = {"archive_X": archive.X, "archive_J": archive.J, "population_X": pop.X, "population_J": pop.J,
              "reference_point": ref}
    return row, arrays
