"""Exp 4 compiled whole (``dc_kernels.run_closed_loop_moo``) against the engine it replaces.

The reference is ``dc_motor.closed_loop(..., whole_run=False)``: the numpy NSGA-II / PSO in the
Python on-line loop around the compiled window problem (today's results/exp4). The compiled run
must give the same row and every array bit for bit, for both algorithms and for the options
that change its code paths (violation measure, memory, constraints over the window, L_p with a
non-special eta, the filter, seeding, the algorithms' params, odd and even NP).
"""
import numpy as np
import pytest
import yaml

from motorde.families.dc_motor import loop as dm
from motorde.runner.config import resolve_config

# every case runs its own configs: the long ones may run on both xdist workers (tests/conftest.py)
pytestmark = pytest.mark.spread

OPTION_SETS = {
    "exp4": {},
    "count": {"optimiser.violation_measure": "count"},
    "memory": {"memory.enabled": True, "decision.set": "archive", "memory.cap": 12},
    "memory-population": {"memory.enabled": True, "memory.reevaluate": False, "decision.set": "population"},
    "u-over-window": {"window.constraint_u_over": "window", "window.constraint_u": "raw"},
    "lp-eta-3": {"decision.eta": 3.0, "decision.weights": [0.5, 0.5]},
    "filter": {"filter.kind": "two_tap", "filter.init": "zero", "memory.seed_previous": "none",
               "controller.acceleration": "plant"},
    "small-even": {"optimiser.NP": 10, "optimiser.G_max": 20, "optimiser.violation_measure": "count"},
    "odd-short": {"optimiser.NP": 7, "optimiser.G_max": 5, "window.quadrature": "trapezoid"},
}
PARAMS = {
    "nsga2": [{}, {"eta_c": 5.0, "p_c": 1.0, "p_var": 1.0, "eta_m": 3.0, "p_m": 0.3}],
    "pso": [{}, {"v_max": None, "n_leaders": 5, "chi": 0.6, "phi1": 1.5, "phi2": 2.5}],
}


def _cfg(t_final: float, options: dict, algorithm: str, params: dict) -> tuple[dict, dict]:
    with open("configs/exp4.yaml") as fh:
        raw = yaml.safe_load(fh)
    raw["plant"] = {**raw["plant"], "t_final": t_final}
    for dotted, value in options.items():
        section, key = dotted.split(".")
        raw[section] = {**raw.get(section, {}), key: value}
    raw["algorithms"] = [{**a, "params": {**a["params"], **params}} for a in raw["algorithms"] if a["name"] == algorithm]
    cfg = resolve_config(raw)
    entry = cfg["algorithms"][0]
    return cfg, {**entry["variants"][0], "params": entry["params"]}


def _assert_same_run(cfg: dict, algorithm: str, variant: dict, seed: int) -> dict:
    whole = dm.closed_loop(cfg, algorithm, variant, seed, cfg["base_seed"])
    loop = dm.closed_loop(cfg, algorithm, variant, seed, cfg["base_seed"], whole_run=False)
    assert whole.arrays.keys() == loop.arrays.keys()
    for key in loop.arrays:
        assert np.array_equal(whole.arrays[key], loop.arrays[key], equal_nan=True), key
    row = {k: v for k, v in loop.row.items() if k != "wall_seconds"}
    assert {k: v for k, v in whole.row.items() if k != "wall_seconds"} == row
    return row


@pytest.mark.parametrize("algorithm", ["nsga2", "pso"])
@pytest.mark.parametrize("options", list(OPTION_SETS))
def test_whole_run_equals_the_python_loop(algorithm, options):
    for i, params in enumerate(PARAMS[algorithm]):
        cfg, variant = _cfg(0.25, OPTION_SETS[options], algorithm, params)
        row = _assert_same_run(cfg, algorithm, variant, seed=i)
        assert row["n_evaluations"] > 0


# the readings of Exp 4 (docs/reproduction-exp4.md): every code path of the new params, some
# with the memory (the induced population, the decision over it) or the count measure
READINGS = [
    ("nsga2", {"constraint_handling": "feasibility_rules"}, {}),
    ("nsga2", {"constraint_handling": "feasibility_rules"}, {"optimiser.violation_measure": "count",
                                                             "memory.enabled": True, "decision.set": "archive"}),
    ("pso", {"form": "inertia", "phi1": 2.0, "phi2": 2.0, "v_max": None}, {}),
    ("pso", {"topology": "ring"}, {"optimiser.violation_measure": "count"}),
    ("pso", {"leader": "best"}, {"memory.enabled": True, "memory.seed_fraction": 0.0}),
    ("pso", {"leader": "best", "topology": "ring", "constraint_handling": "constrained_domination"},
     {"optimiser.ranking": "j1", "decision.eta": 3.0}),
    ("pso", {"constraint_handling": "constrained_domination", "form": "inertia", "w_start": 0.7, "w_end": 0.7},
     {"optimiser.NP": 7, "optimiser.G_max": 4}),
]


@pytest.mark.parametrize("case", range(len(READINGS)))
def test_exp4_readings_whole_run_equals_the_python_loop(case):
    algorithm, params, options = READINGS[case]
    cfg, variant = _cfg(0.2, options, algorithm, params)
    row = _assert_same_run(cfg, algorithm, variant, seed=case)
    assert row["n_evaluations"] > 0


def test_exp4_readings_change_the_run():
    """Each reading of a PSO / NSGA-II param changes the run it is given to (so the agreement
    above is not the default's twice)."""
    def error(algorithm: str, params: dict) -> float:
        cfg, variant = _cfg(0.15, {}, algorithm, params)
        return dm.closed_loop(cfg, algorithm, variant, 0, cfg["base_seed"]).row["mean_abs_error"]

    base = {a: error(a, {}) for a in ("nsga2", "pso")}
    for algorithm, params in (("nsga2", {"constraint_handling": "feasibility_rules"}), ("pso", {"form": "inertia"}),
                              ("pso", {"topology": "ring"}), ("pso", {"leader": "best"}),
                              ("pso", {"constraint_handling": "constrained_domination"})):
        assert error(algorithm, params) != base[algorithm], params


@pytest.mark.slow
@pytest.mark.parametrize("algorithm", ["nsga2", "pso"])
def test_full_length_exp4_run_equals_the_python_loop(algorithm):
    # what only a long run meets: the load step switching on and off (Table 1, here moved into
    # [0.4, 0.7] s), the drifts over many windows, the memory and the fronts outgrowing their first
    # buffers; 190 windows instead of the 590 of t_f = 3 s, a third of the time (~12 s on 2 cores)
    cfg, variant = _cfg(1.0, {"plant.load_window": [0.4, 0.7]}, algorithm, {})
    row = _assert_same_run(cfg, algorithm, variant, seed=1)
    assert np.isfinite(row["mean_abs_error"])
