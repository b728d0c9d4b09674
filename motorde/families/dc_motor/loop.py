"""The DC-motor closed loop of Algorithm 1 and its experiment family.

Sampling: t_k = k dt, k = 0..n (n = t_f / dt). At step k the plant moves from x_k to
x_{k+1} under u_k (Algorithm 1 line 3); while t_k < dw the input is u_initial (line 5);
afterwards a window problem is solved and u_{k+1} is computed (lines 7-30).

``controller.timing`` (reading note 0):
  current: the window ends at t_{k+1} and u_{k+1} uses x_{k+1}, the newest measurement;
  delayed: Algorithm 1 read literally, the window ends at t_k and u_{k+1} uses x_k.
"""
from __future__ import annotations

import math
import time

import numpy as np

from motorde.controllers.inverse_dynamics import (ACCELERATION_ESTIMATES, KD, KP, P1P6_SIGNS, W_REF,
                                                  acceleration_estimate, control)
from motorde.controllers.parameter_filter import FILTER_INITS, FILTER_KINDS, eq28_filter, filter_state
from motorde.core.errors import ConfigError
from motorde.core.problem import VIOLATION_MEASURES
from motorde.core.schema import Field
from motorde.core.seeding import STREAM_NOISE, STREAM_OPTIMISER, run_generator
from motorde.families.dc_motor.options import (CONSTRAINT_U, CONSTRAINT_U_OVER, DECISION_SETS, NDS_COUNTS, SEED_PREVIOUS,
                                           TIMINGS)
from motorde.families.dc_motor.result import ClosedLoopResult, summarise_run
from motorde.families.dc_motor.online import OnlineSettings, solve_window
from motorde.optimisers.de_config import de_settings, lp_weights_field
from motorde.optimisers.de_variants import BOUNDS_HANDLING, CTR_BIN_BASES, DIR_ORDERS, INDEX_SAMPLERS
from motorde.optimisers.decision import DECISION_RULES, RANKINGS
from motorde.optimisers.mde import DESettings, mde_optimise
from motorde.optimisers.selection import SURVIVAL, TIE_RULES
from motorde.plants.dc_motor import euler_step, nominal_parameters, true_parameters
from motorde.problems.dc_window import ENGINES, QUADRATURES, ControlContext, DCWindowProblem, WindowData

# the baselines run the same loop without an optimiser: the controller of DC eq. 2 is given the
# true p(t) (oracle) or Table 1's nominal parameters for the whole run (nominal: no tuning at all)
BASELINES = ("oracle", "nominal")
ONLINE_ALGORITHMS = ("mde",) + BASELINES  # extended by registry (nsga2, pso)
# what ``optimiser.engine: numba`` runs as one compiled call (families.dc_motor.fast)
WHOLE_RUN_COMPILED = ("mde", "nsga2", "pso")


def _vec(n: int, doc: str, default) -> Field:
    return Field(list, default, doc, item=Field(float, 0.0), length=n)


# Bounds near the float64 limit make p_max - p_min and the DE differences overflow (RuntimeWarnings
# outside the guarded window simulation); at +-1e200 every candidate still blows up quietly
# (tests/families/dc_motor/test_numerical_faults.py), and the widest paper bound is 1200.
BOUND_LIMIT = 1e200


def _bound_vec(doc: str, default) -> Field:
    return Field(list, default, doc, item=Field(float, 0.0, low=-BOUND_LIMIT, high=BOUND_LIMIT), length=6)


def _positive(doc: str, default: float) -> Field:
    return Field(float, default, doc, low=0.0, low_open=True)


SCHEMA = {
    "plant": {
        "dt": _positive("Sampling and Euler step Delta t (s), Sec. IV.", 0.005),
        "t_final": _positive("Simulated time t_f (s), Sec. IV.", 3.0),
        "x0": _vec(3, "Initial state x(0) = [q, dq, i], DC eq. 20.", [0.0, 0.0, 0.0]),
        "u_initial": Field(float, 20.0, "Input applied while t < dw (V), Algorithm 1 line 5."),
        "drift": Field(float, 0.1, "Relative amplitude of the sinusoidal drifts of Table 1.", low=0.0, high=0.9),
        "load": Field(float, 0.05, "Load torque tau_L on the load window (N m), Table 1."),
        "load_window": _vec(2, "Interval [t_on, t_off] of the load step (s).", [1.0, 2.0]),
        "clip_u": Field(bool, False, "Plant saturates u to [u_min, u_max] (reading note 3). With true, bound "
                        "violations are zero by construction."),
        "noise_std": Field(list, [0.0, 0.0, 0.0], "Std of Gaussian noise on the measured [q, dq, i] (beyond "
                           "the paper; 0 = off).", item=Field(float, 0.0, low=0.0), length=3),
    },
    "controller": {
        "kp": Field(float, KP, "Proportional gain k_p, DC eq. 2."),
        "kd": Field(float, KD, "Derivative gain k_d, DC eq. 2."),
        "w_ref": Field(float, W_REF, "Velocity reference w_r (rad/s)."),
        "p1p6_sign": Field(str, "derived", "Sign of the pb1*pb6 term of DC eq. 2 (reading note 2): derived "
                           "from DC eq. 1 (-) or as printed (+).", choices=tuple(P1P6_SIGNS)),
        "acceleration": Field(str, "model", "Estimate of dx2/dt in de (reading note 2).",
                              choices=ACCELERATION_ESTIMATES),
        "timing": Field(str, "current", "Which measurement u(t+dt) is computed from (reading note 0).",
                        choices=TIMINGS),
        "u_min": Field(float, 0.0, "Lower bound u_MIN of g2 (V), reading note 3."),
        "u_max": Field(float, 36.0, "Upper bound u_MAX of g1 (V), reading note 3."),
    },
    "window": {
        "dw": _positive("Window length Delta w (s); a whole multiple of dt.", 0.05),
        "quadrature": Field(str, "rectangle", "Discretisation of the J1/J2 integrals (reading note 9).",
                            choices=QUADRATURES),
        "constraint_u_over": Field(str, "next", "Where g1/g2 are checked: the next control only, or also "
                                   "at every sample t_n of the window, as DC eqs. 15-16 write "
                                   "'|t_n in Omega' (reading note 3).", choices=CONSTRAINT_U_OVER),
        "constraint_u": Field(str, "applied", "Which u enters g1/g2: the one applied after the filter of "
                              "DC eq. 28 or the raw candidate's (reading note 3).", choices=CONSTRAINT_U),
    },
    "bounds": {
        "p_min": _bound_vec("Lower design bounds p_MIN, Sec. IV.", [0.0, 0.0, 0.0, 0.0, 0.0, -150.0]),
        "p_max": _bound_vec("Upper design bounds p_MAX, Sec. IV.", [2.0, 1200.0, 5.0, 100.0, 10.0, 150.0]),
    },
    "optimiser": {
        "NP": Field(int, 25, "Population size NP, Sec. IV (each variant needs enough members for its "
                    "distinct indices: 3 for best/1, 4 for rand/1, 5 for rand/2/dir).", low=3, high=10000),
        "G_max": Field(int, 50, "Generations per window G_Max, Sec. IV.", low=1, high=100000),
        "CR": Field(float, 0.8, "Crossover rate CR, Sec. IV.", low=0.0, high=1.0),
        "ranking": Field(str, "lp", "Definition of 'best' and of rand/2/dir's order (reading note 10).",
                         choices=RANKINGS),
        "tie_rule": Field(str, "coin", "Feasible non-dominated pair in Algorithm 2.", choices=TIE_RULES),
        "survival": Field(str, "pareto", "Survival criterion between feasible parent and child (reading "
                          "note 12: the Table 4 caption's 'j1').", choices=SURVIVAL),
        "bounds_handling": Field(str, "constraint", "How trial vectors outside the box are treated (note 5).",
                                 choices=BOUNDS_HANDLING),
        "violation_measure": Field(str, "magnitude", "Algorithm 2 line 14: number of violated constraints "
                                   "or normalised magnitude (note 4).", choices=VIOLATION_MEASURES),
        "current_to_rand_bin_base": Field(str, "r3", "Attraction vector of current-to-rand/1/bin: x_r3, or "
                                          "x_best as typeset in DC eq. 26 (note 10).", choices=CTR_BIN_BASES),
        "index_sampler": Field(str, "sequential", "Sampler of the distinct indices r1 != r2 != r3 (!= r4) != i of Algorithm 1 line 16: "
                               "sequential (k draws per member, the default) or argsort (an NP x NP block of "
                               "uniforms per generation, the stream of results before issue 26). Both draw "
                               "uniform ordered tuples; they differ in the random stream only.", choices=INDEX_SAMPLERS),
        "dir_order": Field(str, "ranking", "rand/2/dir's f(w1) < f(w2) (note 18): the constrained order of "
                           "optimiser.ranking, Pareto rank then crowding, Algorithm 2's pairwise feasibility rules, "
                           "or the order of the draw (docs/reproduction.md).", choices=DIR_ORDERS),
        "engine": Field(str, "numba", "Implementation of the closed loop for algorithms mde, nsga2 and pso: "
                        "numba (the compiled kernels of motorde.kernels, whole run in one call) or numpy "
                        "(the reference). Both draw the same random numbers; the results are the same up "
                        "to J1/J2's summation order.",
                        choices=ENGINES),
    },
    "memory": {
        "enabled": Field(bool, True, "External memory of non-dominated solutions (Exp 1: on; Exp 2-3: off)."),
        "reevaluate": Field(bool, True, "Re-evaluate the memory on each new window (reading note 6)."),
        "seed_fraction": Field(float, 0.5, "At most this fraction of NP comes from the memory.", low=0.0, high=1.0),
        "seed_previous": Field(str, "filtered", "Without memory members, which previous p_bar seeds the "
                               "population: the filtered (applied) or the raw choice (note 8), or none "
                               "(NP random individuals).",
                               choices=SEED_PREVIOUS),
        "cap": Field(int, 0, "At most this many memory members after each window's generations, the best by "
                     "L_p (DC eq. 27), as Sec. III.B.4 picks seeds from a large memory; 0 = uncapped "
                     "(a mean_nds reading, docs/reproduction.md).", low=0, high=100000),
        "nds_count": Field(str, "end", "Which memory size a window reports into mean_nds: after the last "
                           "generation (end) or the memory the window starts from, after re-evaluation "
                           "(start; 0 at the first window). Memory on only.", choices=NDS_COUNTS),
    },
    "decision": {
        "rule": Field(str, "lp", "Decision maker: L_p compromise (DC eq. 27) or lowest J1 (Exp 3).",
                      choices=DECISION_RULES),
        "set": Field(str, "archive", "Set the choice is made from when the memory is on (note 7/12).",
                      choices=DECISION_SETS),
        "weights": lp_weights_field("L_p weights w = (w1, w2), Sec. III.B.3."),
        "eta": Field(float, 2.0, "L_p exponent eta.", low=1.0),
    },
    "filter": {
        "kind": Field(str, "ema", "Reading of DC eq. 28 (note 8): ema y = a x + (1-a) y_prev; two_tap "
                      "y = a x_k + (1-a) x_(k-1); none.", choices=FILTER_KINDS),
        "alpha": Field(float, 0.5, "Smoothing factor alpha.", low=0.0, high=1.0, low_open=True),
        "init": Field(str, "first", "Filter state at the first window: the first choice, or p_bar = 0 of "
                      "Algorithm 1 line 1.", choices=FILTER_INITS),
    },
    "metrics": {
        "t_start": Field(float, 0.1, "Errors are averaged over t in [t_start, t_f] (Sec. IV).", low=0.0),
        "diverge_abs_error": _positive("A run has diverged when |w_r - x2| exceeds this (rad/s) or a state "
                                       "is not finite.", 1000.0),
    },
}


def _de_settings(cfg: dict, variant: dict) -> DESettings:
    return de_settings(cfg["optimiser"], cfg["decision"], variant["name"], variant["F"], variant.get("K", 0.0))


def make_optimiser(algorithm: str, cfg: dict, variant: dict | None):
    """A callable ``(problem, pop, archive, rng) -> (pop, archive)`` for one window."""
    if algorithm == "mde":
        s = _de_settings(cfg, variant)
        return lambda problem, pop, archive, rng: mde_optimise(problem, pop, archive, rng, s)
    from motorde.optimisers import registry  # NSGA-II / PSO live beside the DE
    return registry.online_optimiser(algorithm, cfg, (variant or {}).get("params", {}))


def closed_loop(cfg: dict, algorithm: str, variant: dict | None, seed: int, base_seed: int,
                whole_run: bool = True) -> ClosedLoopResult:
    """Simulate Algorithm 1 for one run. ``cfg`` is the resolved family config.

    With ``optimiser.engine: numba`` the run of "mde", "nsga2" and "pso" is one compiled call
    (``families.dc_motor.fast``). ``whole_run=False`` keeps this Python loop around the optimiser instead,
    the window problem's J and G still compiled (for nsga2 and pso the engine before the whole
    run was compiled, kept as its benchmark baseline and test reference: the same results).
    """
    if cfg["optimiser"]["engine"] == ENGINES.numba and whole_run and algorithm in WHOLE_RUN_COMPILED:
        # imported lazily: numba loads only when used
        from motorde.families.dc_motor.fast import fast_closed_loop
        return fast_closed_loop(cfg, algorithm, variant, seed, base_seed)
    t0 = time.perf_counter()
    pl, ct, wn, fl, mm, dc = (cfg[k] for k in ("plant", "controller", "window", "filter", "memory", "decision"))
    dt = pl["dt"]
    n = int(round(pl["t_final"] / dt))
    nw = int(round(wn["dw"] / dt))
    rng = run_generator(base_seed, seed, STREAM_OPTIMISER)
    noise_rng = run_generator(base_seed, seed, STREAM_NOISE)
    noise_std = np.asarray(pl["noise_std"], float)
    p_min, p_max = np.asarray(cfg["bounds"]["p_min"]), np.asarray(cfg["bounds"]["p_max"])
    sign = P1P6_SIGNS[ct["p1p6_sign"]]
    u_lo, u_hi = ct["u_min"], ct["u_max"]
    lw = tuple(pl["load_window"])

    t = np.arange(n + 1) * dt
    p_true = true_parameters(t, pl["drift"], pl["load"], lw)          # (n+1, 6)
    x = np.full((n + 1, 3), np.nan)                                    # true states
    y = np.full((n + 1, 3), np.nan)                                    # measured states
    u = np.full(n + 1, np.nan)                                         # commanded input
    p_applied = np.zeros((n + 1, 6))
    p_raw = np.zeros((n + 1, 6))
    n_win = max(n - nw, 0)
    win = {k: np.full(n_win, np.nan) for k in ("J1", "J2", "n_front", "n_feasible", "chosen_feasible")}
    x[0] = pl["x0"]
    y[0] = x[0] + noise_std * noise_rng.standard_normal(3)
    u[0] = pl["u_initial"]

    online = OnlineSettings(NP=cfg["optimiser"]["NP"], memory=mm["enabled"], reevaluate=mm["reevaluate"],
                            seed_fraction=mm["seed_fraction"], decision_rule=dc["rule"], decision_set=dc["set"],
                            weights=tuple(dc["weights"]), eta=dc["eta"],
                            violation_measure=cfg["optimiser"]["violation_measure"], cap=mm["cap"])
    optimise = None if algorithm in BASELINES else make_optimiser(algorithm, cfg, variant)
    p_nominal = nominal_parameters()
    memory = None
    front_X = np.empty((0, 6))
    front_J = np.empty((0, 2))
    fronts: list[np.ndarray] = []  # each window's front J (n_front, 2), for `motorde plot --t`
    n_eval = 0
    diverged = False
    filter_started = fl["init"] == FILTER_INITS.zero
    for k in range(n):
        u_plant = np.clip(u[k], u_lo, u_hi) if pl["clip_u"] else u[k]
        x[k + 1] = euler_step(x[k], u_plant, p_true[k], dt)
        y[k + 1] = x[k + 1] + noise_std * noise_rng.standard_normal(3)
        err = ct["w_ref"] - x[k + 1, 1]
        if not (np.isfinite(x[k + 1]).all() and abs(err) <= cfg["metrics"]["diverge_abs_error"]):
            diverged = True
            break
        if k < nw:
            u[k + 1] = pl["u_initial"]
            continue
        end = k + 1 if ct["timing"] == TIMINGS.current else k
        start = end - nw
        y_ctrl = y[end]
        if algorithm == "oracle":
            p_applied[k + 1] = p_raw[k + 1] = p_true[k + 1]
        elif algorithm == "nominal":
            p_applied[k + 1] = p_raw[k + 1] = p_nominal
        else:
            prev_applied, prev_raw = p_applied[k], p_raw[k]
            # DC eq. 28's state; None until the filter has started (filter.init) or with kind none
            p_prev = filter_state(fl["kind"], prev_applied, prev_raw) if filter_started else None
            ctx = ControlContext(x=y_ctrl, x2_prev=y[end - 1, 1], p_true=p_true[end],
                                 p_prev=p_prev if wn["constraint_u"] == CONSTRAINT_U.applied else None,
                                 alpha=fl["alpha"], kp=ct["kp"], kd=ct["kd"], w_ref=ct["w_ref"],
                                 p1p6_sign=sign, acceleration=ct["acceleration"], dt=dt)
            if wn["constraint_u_over"] == CONSTRAINT_U_OVER.window:
                ctx.x_window = y[start:end]
                ctx.x2_prev_window = y[np.maximum(np.arange(start, end) - 1, 0), 1]
                ctx.p_true_window = p_true[start:end]
            window = WindowData(y[start].copy(), u[start:end].copy(), y[start + 1:end + 1].copy(), dt)
            # engine numba here (whole_run=False): the optimiser stays numpy, the window
            # problem's J/G come from the compiled kernel
            problem = DCWindowProblem(window, ctx, p_min, p_max, u_lo, u_hi, wn["quadrature"],
                                      engine=cfg["optimiser"]["engine"])
            previous = {SEED_PREVIOUS.filtered: prev_applied, SEED_PREVIOUS.raw: prev_raw,
                        SEED_PREVIOUS.none: None}[mm["seed_previous"]]
            out = solve_window(problem, optimise, memory, previous, rng, online)
            memory = out.memory
            n_eval += problem.n_evaluations
            i = k - nw
            win["J1"][i], win["J2"][i] = out.chosen_J
            win["n_front"][i] = len(out.front) if mm["nds_count"] == NDS_COUNTS.end else out.n_start
            win["n_feasible"][i] = out.n_feasible
            win["chosen_feasible"][i] = out.chosen_feasible
            front_X, front_J = out.front.X, out.front.J
            fronts.append(front_J)
            p_raw[k + 1] = out.chosen
            p_applied[k + 1] = out.chosen if p_prev is None else eq28_filter(out.chosen, p_prev, fl["alpha"])
            filter_started = True
        pa = p_applied[k + 1][None, :]
        acc = acceleration_estimate(ct["acceleration"], y_ctrl, pa, x2_prev=y[end - 1, 1], dt=dt,
                                    p_true=p_true[end])
        u[k + 1] = control(y_ctrl, pa, acc, kp=ct["kp"], kd=ct["kd"], w_ref=ct["w_ref"], p1p6_sign=sign)[0]
        if not np.isfinite(u[k + 1]):
            diverged = True
            break

    return summarise_run(cfg, algorithm, t, x, y, u, p_applied, p_raw, p_true, win, front_X, front_J,
                         n_eval, diverged, t0, window_fronts=np.concatenate(fronts) if fronts else None)


# --- family interface used by the runner ------------------------------------------------------

def run_bytes_estimate(cfg: dict) -> float:
    """Bytes of the arrays one closed-loop run allocates (an upper estimate, either engine).

    Trajectories: t, x, y, u, p_applied, p_raw, p_true and the window diagnostics, 32 float64 per
    step; a window evaluation: states and sensitivities of up to 2 NP candidates over dw / dt + 1
    samples (xb (N, m+1, 3) and S (N, m+1, 6, 3) of dc_window, 24 float64 per candidate sample).
    """
    pl = cfg["plant"]
    n = pl["t_final"] / pl["dt"]
    m = cfg["window"]["dw"] / pl["dt"]
    return 8.0 * (32.0 * (n + 1) + 24.0 * 2 * cfg["optimiser"]["NP"] * (m + 1))


def check(cfg: dict) -> None:
    """Cross-field checks beyond single keys and the run-size limits; raises ConfigError."""
    from motorde.runner.limits import check_run_bytes, check_time_grid
    pl, wn = cfg["plant"], cfg["window"]
    ratio = wn["dw"] / pl["dt"]
    if not math.isfinite(ratio) or abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
        raise ConfigError("window.dw", wn["dw"], f"a whole multiple of plant.dt = {pl['dt']:g}")
    if pl["t_final"] <= wn["dw"]:
        raise ConfigError("plant.t_final", pl["t_final"], f"a value greater than window.dw = {wn['dw']:g}")
    n = check_time_grid(pl["dt"], pl["t_final"])
    t_start = cfg["metrics"]["t_start"]
    if math.ceil(t_start / pl["dt"] - 1e-9) > n:  # the same k0 as summarise_run: at least one error sample
        raise ConfigError("metrics.t_start", t_start, f"a value at most the last sample time n dt = {n * pl['dt']:g} "
                          f"of plant.t_final = {pl['t_final']:g} (errors are averaged over [t_start, t_final])")
    t_on, t_off = pl["load_window"]
    if not t_on < t_off:
        raise ConfigError("plant.load_window", pl["load_window"], "[t_on, t_off] with t_on < t_off "
                          "(for no load set plant.load: 0)")
    # with at most MAX_STEPS steps the trajectories stay below 256 MB: only NP x dw/dt can go beyond
    check_run_bytes(run_bytes_estimate(cfg), "optimiser.NP", cfg["optimiser"]["NP"],
                    f"2 NP candidates x window.dw / plant.dt = {round(ratio)} samples per window evaluation")
    ct = cfg["controller"]
    if ct["u_min"] >= ct["u_max"]:
        raise ConfigError("controller.u_min", ct["u_min"], f"a value below controller.u_max = {ct['u_max']:g}")
    lo, hi = cfg["bounds"]["p_min"], cfg["bounds"]["p_max"]
    for j, (a, b) in enumerate(zip(lo, hi)):
        if a >= b:
            raise ConfigError(f"bounds.p_min[{j}]", a, f"a value below bounds.p_max[{j}] = {b:g}")
