"""The closed loop of DC Algorithm 1 for a registered plant and controller (``family: online``).

The same loop as the DC motor's ``loop.closed_loop`` with the "current" timing: at step k the
true plant moves from x_k to x_{k+1} under the (saturated) u_k, with its drifting parameters and
disturbances; once a window is full the window problem of the last ``dw / dt`` samples is solved
(``families.dc_motor.online.solve_window``: induced population, optimiser, memory, decision), the
choice is filtered (DC eq. 28) and the law gives u_{k+1} from the newest measurement. The
random streams are the DC motor's (optimiser and noise, ``core.seeding``), so run i of any plant
starts from the same numbers.
"""
from __future__ import annotations

import time
from functools import lru_cache

import numpy as np

from motorde.controllers.parameter_filter import FILTER_INITS, eq28_filter, filter_state
from motorde.core.problem import Evaluation
from motorde.core.seeding import STREAM_NOISE, STREAM_OPTIMISER, run_generator
from motorde.families.dc_motor.loop import make_optimiser
from motorde.families.dc_motor.online import OnlineSettings, solve_window
from motorde.families.dc_motor.options import NDS_COUNTS, SEED_PREVIOUS
from motorde.families.dc_motor.result import ClosedLoopResult, summarise_run
from motorde.problems.dc_window import ENGINES
from motorde.problems.online_window import CONTROLLERS, PLANTS, ControlSetting, OnlineWindowProblem, lookup

WINDOW_KEYS = ("J1", "J2", "n_front", "n_feasible", "chosen_feasible")


def reference(t: np.ndarray, ref: dict) -> np.ndarray:
    """r(t) (n+1,) of the ``reference:`` section."""
    if ref["kind"] == "constant":
        return np.full(t.shape, ref["value"])
    if ref["kind"] == "step":
        return np.where(t >= ref["t_step"], ref["value"], 0.0)
    from motorde.kernels import libm  # the C library's sin: the same floats on every CPU (core.portable)

    return ref["value"] + ref["amplitude"] * libm.sin(2.0 * np.pi * t / ref["period"])


@lru_cache(maxsize=None)
def compiled_evaluator(plant_name: str, controller_name: str):
    """``evaluate(problem, X) -> Evaluation`` through the compiled loop of ``kernels.online`` around
    the plant's and controller's jit functions (built once per process)."""
    from motorde.kernels.online import make_window_evaluator

    plant, ctl = PLANTS[plant_name], CONTROLLERS[controller_name]
    kernel = make_window_evaluator(*plant.jit, ctl.jit, plant.n_x, plant.n_p)
    names = tuple(ctl.gains)

    def evaluate(pr: OnlineWindowProblem, X: np.ndarray) -> Evaluation:
        c = pr.ctl
        P = np.ascontiguousarray(X, dtype=float)
        J, G = np.empty((len(P), 2)), np.empty((len(P), 2 + 2 * plant.n_p))
        p_prev = np.zeros(plant.n_p) if c.p_prev is None else np.ascontiguousarray(c.p_prev, float)
        kernel(P, float(pr.t0), np.ascontiguousarray(pr.x_start, float), np.ascontiguousarray(pr.u, float),
               np.ascontiguousarray(pr.x_meas, float), float(pr.dt), pr.weights, float(c.t),
               np.ascontiguousarray(c.x, float), float(c.r), p_prev, c.p_prev is not None, float(c.alpha),
               np.array([float(c.gains[g]) for g in names]), pr.lower, pr.upper, pr.u_min, pr.u_max, J, G)
        return Evaluation(J, G)

    return evaluate


def closed_loop(cfg: dict, algorithm: str, variant: dict | None, seed: int, base_seed: int) -> ClosedLoopResult:
    """One run of ``family: online``: the row and arrays of a DC-motor run, plus ``r``."""
    t0 = time.perf_counter()
    pl, ct, wn, fl, mm, dc = (cfg[k] for k in ("plant", "controller", "window", "filter", "memory", "decision"))
    plant, ctl = lookup(PLANTS, pl["name"]), lookup(CONTROLLERS, ct["name"])
    gains = {**ctl.gains, **ct["gains"]}
    fast = compiled_evaluator(pl["name"], ct["name"]) if cfg["optimiser"]["engine"] == ENGINES.numba else None
    dt, nx = pl["dt"], plant.n_x
    n, nw = int(round(pl["t_final"] / dt)), int(round(wn["dw"] / dt))
    rng = run_generator(base_seed, seed, STREAM_OPTIMISER)
    noise_rng = run_generator(base_seed, seed, STREAM_NOISE)
    noise = np.zeros(nx) if pl["noise_std"] is None else np.asarray(pl["noise_std"], float)
    p_min, p_max = np.asarray(cfg["bounds"]["p_min"], float), np.asarray(cfg["bounds"]["p_max"], float)
    u_lo, u_hi = ct["u_min"], ct["u_max"]
    t = np.arange(n + 1) * dt
    r = reference(t, cfg["reference"])
    p_true = np.asarray(plant.p_true(t), float)
    push = None if plant.disturbance is None else np.asarray(plant.disturbance(t), float)

    x, y = np.full((n + 1, nx), np.nan), np.full((n + 1, nx), np.nan)
    u = np.full(n + 1, np.nan)
    p_applied, p_raw = np.zeros((n + 1, plant.n_p)), np.zeros((n + 1, plant.n_p))
    win = {key: np.full(max(n - nw, 0), np.nan) for key in WINDOW_KEYS}
    x[0] = plant.x0 if pl["x0"] is None else pl["x0"]
    y[0] = x[0] + noise * noise_rng.standard_normal(nx)
    u[0] = pl["u_initial"]
    settings = OnlineSettings(NP=cfg["optimiser"]["NP"], memory=mm["enabled"], reevaluate=mm["reevaluate"],
                              seed_fraction=mm["seed_fraction"], decision_rule=dc["rule"], decision_set=dc["set"],
                              weights=tuple(dc["weights"]), eta=dc["eta"],
                              violation_measure=cfg["optimiser"]["violation_measure"], cap=mm["cap"])
    optimise = None if algorithm in ("oracle", "nominal") else make_optimiser(algorithm, cfg, variant)
    state = {"memory": None, "front_X": np.empty((0, plant.n_p)), "front_J": np.empty((0, 2)), "n_eval": 0,
             "started": fl["init"] == FILTER_INITS.zero}
    fronts: list[np.ndarray] = []
    diverged = False
    for k in range(n):
        u_k = np.clip(u[k], u_lo, u_hi) if pl["clip_u"] else u[k]
        with np.errstate(all="ignore"):  # the user's functions: a bad candidate is infeasible, not an error
            dx = plant.rhs(t[k], x[k][None], np.array([u_k]), p_true[k][None])[0]
            # without a disturbance no 0 is added: x + dt f, the DC motor's euler_step to the bit
            x[k + 1] = x[k] + dt * (dx if push is None else dx + push[k])
        y[k + 1] = x[k + 1] + noise * noise_rng.standard_normal(nx)
        if not (np.isfinite(x[k + 1]).all() and abs(r[k + 1] - x[k + 1, plant.output]) <= cfg["metrics"]["diverge_abs_error"]):
            diverged = True
            break
        if k < nw:
            u[k + 1] = pl["u_initial"]
            continue
        start, end = k + 1 - nw, k + 1
        if optimise is None:
            p_applied[end] = p_raw[end] = p_true[end] if algorithm == "oracle" else plant.p_nominal
        else:
            p_prev = filter_state(fl["kind"], p_applied[k], p_raw[k]) if state["started"] else None
            problem = OnlineWindowProblem(plant, ctl, t[start], y[start].copy(), u[start:end].copy(),
                                          y[start + 1:end + 1].copy(), dt,
                                          ControlSetting(t[end], y[end], r[end], p_prev, fl["alpha"], gains),
                                          p_min, p_max, u_lo, u_hi, wn["quadrature"], compiled=fast)
            seed_from = {SEED_PREVIOUS.filtered: p_applied[k], SEED_PREVIOUS.raw: p_raw[k],
                         SEED_PREVIOUS.none: None}[mm["seed_previous"]]
            outcome = solve_window(problem, optimise, state["memory"], seed_from, rng, settings)
            _record(win, k - nw, outcome, mm["nds_count"])
            state.update(memory=outcome.memory, front_X=outcome.front.X, front_J=outcome.front.J, started=True,
                         n_eval=state["n_eval"] + problem.n_evaluations)
            fronts.append(outcome.front.J)
            p_raw[end] = outcome.chosen
            p_applied[end] = outcome.chosen if p_prev is None else eq28_filter(outcome.chosen, p_prev, fl["alpha"])
        with np.errstate(all="ignore"):  # the user's functions: a bad candidate is infeasible, not an error
            u[end] = np.asarray(ctl.law(t[end], y[end], r[end], p_applied[end][None], gains), float).reshape(-1)[0]
        if not np.isfinite(u[end]):
            diverged = True
            break
    res = summarise_run(cfg, algorithm, t, x, y, u, p_applied, p_raw, p_true, win, state["front_X"],
                        state["front_J"], state["n_eval"], diverged, t0,
                        window_fronts=np.concatenate(fronts) if fronts else None,
                        error=r - x[:, plant.output])
    res.arrays["r"] = r
    res.arrays["e"] = r - x[:, plant.output]  # the error the metrics average (the plant's output is the family's)
    return res


def _record(win: dict, i: int, outcome, nds_count: str) -> None:
    """Window i's diagnostics: the choice's J, the memory size (after the generations, or at the
    window's start: ``memory.nds_count``), the feasible count and the choice's feasibility."""
    win["J1"][i], win["J2"][i] = outcome.chosen_J
    win["n_front"][i] = len(outcome.front) if nds_count == NDS_COUNTS.end else outcome.n_start
    win["n_feasible"][i] = outcome.n_feasible
    win["chosen_feasible"][i] = outcome.chosen_feasible
