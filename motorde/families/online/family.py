"""``family: online``: on-line tuning of a registered plant and controller by the DC paper's method.

The user's plugin supplies the plant (f, its Jacobians, the true drift and disturbances) and the
control law (``problems.online_window``); this family supplies the rest from the DC-motor
machinery: the moving window and its J1/J2/g1-g4, the induced initial population and external
memory around MDE-IIP-NDSM with every option of ``optimiser:``, ``memory:``, ``decision:`` and
``filter:`` (the DC motor's own schema sections), NSGA-II, PSO and any registered optimiser, the
oracle and nominal baselines, the seeding and the row and arrays of a DC-motor run.

The DC motor is one instance (plant ``dc_motor``, controller ``dc_inverse_dynamics``, registered
by ``problems.online_window``): its runs here are the DC-motor family's numpy runs to the bit.
"""
from __future__ import annotations

import math

from motorde.core.errors import ConfigError
from motorde.core.schema import REQUIRED, Field
from motorde.families.dc_motor import family as dc_family
from motorde.families.dc_motor import loop as dc_loop
from motorde.problems.dc_window import ENGINES, QUADRATURES
from motorde.problems.online_window import CONTROLLERS, PLANTS, lookup

REFERENCES = ("constant", "step", "sine")


def _numbers(doc: str, default=None) -> Field:
    return Field(list, default, doc, item=Field(float, 0.0), nullable=default is None)


_OPTIMISER = {**dc_loop.SCHEMA["optimiser"],
              "engine": Field(str, "numpy", "How windows are evaluated: numpy (the plant's vectorised functions) "
                              "or numba (a compiled loop around the plant's and controller's jit functions; the "
                              "optimiser stays numpy). Same results up to the order of sums.", choices=ENGINES)}

SCHEMA = {
    "plant": {
        "name": Field(str, REQUIRED, "A registered plant (a plugin's register_plant; `motorde list plants`)."),
        "dt": Field(float, 0.01, "Sampling and Euler step (s).", low=0.0, low_open=True),
        "t_final": Field(float, 5.0, "Simulated time (s).", low=0.0, low_open=True),
        "x0": _numbers("Initial state; null = the plant's x0."),
        "u_initial": Field(float, 0.0, "Input applied until the first window is full (t < dw)."),
        "clip_u": Field(bool, True, "The actuator saturates u to [u_min, u_max]."),
        "noise_std": _numbers("Std of Gaussian noise on each measured state; null = no noise."),
    },
    "controller": {
        "name": Field(str, REQUIRED, "A registered controller law u = k(t, x, r, p_bar)."),
        "gains": Field(dict, {}, "The law's gains {name: value}; unnamed gains keep the controller's defaults."),
        "u_min": Field(float, -1.0, "Lower actuator limit (g2 of DC eq. 16)."),
        "u_max": Field(float, 1.0, "Upper actuator limit (g1 of DC eq. 15)."),
    },
    "reference": {
        "kind": Field(str, "constant", "r(t): constant value; step from 0 to value at t_step; sine "
                      "value + amplitude sin(2 pi t / period).", choices=REFERENCES),
        "value": Field(float, 0.0, "The reference value (or its offset)."),
        "t_step": Field(float, 0.0, "Time of the step (kind step).", low=0.0),
        "amplitude": Field(float, 0.0, "Amplitude of the sine (kind sine)."),
        "period": Field(float, 1.0, "Period of the sine (s).", low=0.0, low_open=True),
    },
    "window": {
        "dw": Field(float, 0.1, "Window length Delta w (s), a whole multiple of dt.", low=0.0, low_open=True),
        "quadrature": Field(str, "rectangle", "Quadrature of J1 and J2 over the window.", choices=QUADRATURES),
    },
    "bounds": {
        "p_min": Field(list, REQUIRED, "Lower bounds of p_bar (one per plant parameter).", item=Field(float, 0.0)),
        "p_max": Field(list, REQUIRED, "Upper bounds of p_bar.", item=Field(float, 0.0)),
    },
    "optimiser": _OPTIMISER,
    "memory": dc_loop.SCHEMA["memory"],
    "decision": dc_loop.SCHEMA["decision"],
    "filter": dc_loop.SCHEMA["filter"],
    "metrics": {
        "t_start": Field(float, 0.0, "Errors |r - x_out| are averaged over t in [t_start, t_final].", low=0.0),
        "diverge_abs_error": Field(float, 1e6, "A run has diverged when |r - x_out| exceeds this or a state "
                                   "is not finite.", low=0.0, low_open=True),
    },
}
# the row columns the generic report summarises (lower is better) and the per-run arrays it plots
METRICS = ("mean_abs_error", "max_abs_error", "std_abs_error", "mean_nds", "u_violations", "infeasible_choices",
           "n_evaluations")
ARRAYS = {"x": "true states", "y": "measured states", "u": "commanded input", "r": "reference",
          "e": "tracking error r - x_out",
          "p_applied": "applied p_bar", "p_raw": "the decision's p_bar", "p_true": "true parameters",
          "window_J1": "chosen J1 per window", "window_J2": "chosen J2 per window",
          "window_n_front": "memory size per window"}
BASELINES = dc_loop.BASELINES

resolve_algorithms = dc_family.resolve_algorithms
algorithm_names = dc_family.algorithm_names


def used_names(cfg: dict) -> list[tuple[str, str]]:
    """What a run uses by name besides its family and algorithm (its run key counts their plugins)."""
    return [("plant", cfg["plant"]["name"]), ("controller", cfg["controller"]["name"])]


def check(cfg: dict) -> None:
    from motorde.runner.limits import check_time_grid

    pl, ct, wn = cfg["plant"], cfg["controller"], cfg["window"]
    for key, reg in (("plant", PLANTS), ("controller", CONTROLLERS)):
        name = cfg[key]["name"]
        try:
            lookup(reg, name)
        except KeyError:
            raise ConfigError(f"{key}.name", name, "a registered " + key + " (" + (", ".join(sorted(reg)) or
                              "none registered: name the plugin under plugins: or with --plugin") + ")") from None
    plant, law = PLANTS[pl["name"]], CONTROLLERS[ct["name"]]
    ratio = wn["dw"] / pl["dt"]
    if not math.isfinite(ratio) or abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ConfigError("window.dw", wn["dw"], f"a whole multiple of plant.dt = {pl['dt']:g}")
    if pl["t_final"] <= wn["dw"]:
        raise ConfigError("plant.t_final", pl["t_final"], f"a value greater than window.dw = {wn['dw']:g}")
    check_time_grid(pl["dt"], pl["t_final"])
    for key, n in (("x0", plant.n_x), ("noise_std", plant.n_x)):
        if pl[key] is not None and len(pl[key]) != n:
            raise ConfigError(f"plant.{key}", pl[key], f"{n} values (plant {pl['name']} has {n} states)")
    if pl["noise_std"] is not None and min(pl["noise_std"]) < 0:
        raise ConfigError("plant.noise_std", pl["noise_std"], "values >= 0")
    for key in ("p_min", "p_max"):
        if len(cfg["bounds"][key]) != plant.n_p:
            raise ConfigError(f"bounds.{key}", cfg["bounds"][key], f"{plant.n_p} values (plant {pl['name']} "
                              f"has {plant.n_p} parameters)")
    for j, (a, b) in enumerate(zip(cfg["bounds"]["p_min"], cfg["bounds"]["p_max"])):
        if a >= b:
            raise ConfigError(f"bounds.p_min[{j}]", a, f"a value below bounds.p_max[{j}] = {b:g}")
    if ct["u_min"] >= ct["u_max"]:
        raise ConfigError("controller.u_min", ct["u_min"], f"a value below controller.u_max = {ct['u_max']:g}")
    unknown = sorted(set(ct["gains"]) - set(law.gains))
    if unknown:
        raise ConfigError(f"controller.gains.{unknown[0]}", ct["gains"][unknown[0]],
                          f"a gain of controller {ct['name']}: {', '.join(law.gains) or 'it has none'}")
    for g, v in ct["gains"].items():
        if not isinstance(v, (int, float)) or isinstance(v, bool) or not math.isfinite(v):
            raise ConfigError(f"controller.gains.{g}", v, "a finite number")
    if cfg["optimiser"]["engine"] == ENGINES.numba and (plant.jit is None or law.jit is None):
        who = "plant " + pl["name"] if plant.jit is None else "controller " + ct["name"]
        raise ConfigError("optimiser.engine", "numba", f"numpy ({who} has no jit functions; docs/plugins.md, "
                          "'The fast path')")
    dc_family.check_variants(cfg, whole_run_compiled=False)


def deterministic(cfg: dict, algorithm: str) -> bool:
    """The baselines use no random numbers unless measurement noise is on."""
    return algorithm in BASELINES and not any(cfg["plant"]["noise_std"] or [0.0])


def execute(cfg: dict, algorithm: dict, variant: dict, seed: int) -> tuple[dict, dict]:
    from motorde.families.online.loop import closed_loop

    merged = {**variant, "params": algorithm["params"]} if algorithm["params"] else dict(variant)
    res = closed_loop(cfg, algorithm["name"], merged, seed, cfg["base_seed"])
    return res.row, res.arrays
