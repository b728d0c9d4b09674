"""The compiled engine of ``dc_motor.closed_loop`` (``optimiser.engine: numba``) for the algorithms
"mde", "nsga2" and "pso".

:func:`encode_options` maps the resolved config onto the integer/float option codes of
:mod:`motorde.kernels.dc_kernels` (and :func:`encode_moo_options` NSGA-II's / PSO's params onto
its settings array); :func:`fast_closed_loop` draws the measurement noise, calls the whole-run
kernel and builds the same :class:`~motorde.families.dc_motor.result.ClosedLoopResult` (row keys,
array names and shapes) as the numpy reference, through the same ``summarise_run``.

Every option of ``dc_motor.SCHEMA`` is compiled, ``window.constraint_u_over: window`` (g1/g2 at
every window sample, ``dc_window.control_range``) included; there is no fallback to numpy inside
a run. A string option reaches the kernel as its position in its option list (:data:`KERNEL_CODED`),
and the kernel compares it with constants of the same positions (``tests/experiments/
test_dc_option_codes.py``).

Randomness: the optimiser stream is the run's ``numpy.random.Generator`` (``run_generator(...,
STREAM_OPTIMISER)``) handed to the kernel as its PCG64 state, from which the kernel draws numpy's
numbers in the reference's order and shapes; the noise stream (``STREAM_NOISE``) is drawn up front as one (n+1, 3) block of standard
normals, which is the same sequence the reference draws three at a time. The fast and the numpy
engine therefore see the same random numbers; their trajectories separate only when a
last-bit difference of J1/J2 (einsum's summation order) flips a comparison. For NSGA-II and PSO
the kernel's result is the one of the numpy optimisers on the numba-evaluated window problem
(``dc_motor.closed_loop(..., whole_run=False)``), bit for bit: both take their powers from the C
library's pow (``core.portable.power``, ``dc_kernels.np_scalar_power``), never from numpy's
CPU-dispatched loop.
"""
from __future__ import annotations

import time

import numba
import numpy as np

from motorde.controllers.inverse_dynamics import ACCELERATION_ESTIMATES, P1P6_SIGNS
from motorde.controllers.parameter_filter import FILTER_INITS, FILTER_KINDS
from motorde.core.problem import VIOLATION_MEASURES
from motorde.core.seeding import STREAM_NOISE, STREAM_OPTIMISER, run_generator
from motorde.families.dc_motor.options import (CONSTRAINT_U, CONSTRAINT_U_OVER, DECISION_SETS, NDS_COUNTS, SEED_PREVIOUS,
                                           TIMINGS)
from motorde.families.dc_motor.result import ClosedLoopResult, summarise_run
from motorde.kernels import dc_kernels as K
from motorde.optimisers import de_variants as dv
from motorde.optimisers import pso
from motorde.optimisers.decision import DECISION_RULES, RANKINGS
from motorde.optimisers.selection import CONSTRAINT_HANDLING, SURVIVAL, TIE_RULES
from motorde.plants.dc_motor import true_parameters
from motorde.problems.dc_window import quadrature_weights

# (section, key) of a string option -> (its option list, its slot in iopt, the prefix of the
# kernel's code constants: value v has code ``K.<prefix><V upper-cased>`` == its position)
KERNEL_CODED: dict[tuple[str, str], tuple[tuple[str, ...], int, str]] = {
    ("controller", "timing"): (TIMINGS, K.I_TIMING, "TIMING_"),
    ("controller", "acceleration"): (ACCELERATION_ESTIMATES, K.I_ACC, "ACC_"),
    ("window", "constraint_u"): (CONSTRAINT_U, K.I_CONSTRAINT_U, "CU_"),
    ("window", "constraint_u_over"): (CONSTRAINT_U_OVER, K.I_UOVER, "UOVER_"),
    ("optimiser", "bounds_handling"): (dv.BOUNDS_HANDLING, K.I_BOUNDS, "BH_"),
    ("optimiser", "violation_measure"): (VIOLATION_MEASURES, K.I_VIOL, "VM_"),
    ("optimiser", "ranking"): (RANKINGS, K.I_RANKING, "RANK_"),
    ("optimiser", "tie_rule"): (TIE_RULES, K.I_TIE, "TIE_"),
    ("optimiser", "survival"): (SURVIVAL, K.I_SURVIVAL, "SURV_"),
    ("memory", "seed_previous"): (SEED_PREVIOUS, K.I_SEEDPREV, "SEEDPREV_"),
    ("memory", "nds_count"): (NDS_COUNTS, K.I_NDSCOUNT, "NDSCOUNT_"),
    ("decision", "rule"): (DECISION_RULES, K.I_RULE, "RULE_"),
    ("decision", "set"): (DECISION_SETS, K.I_SET, "SET_"),
    ("filter", "kind"): (FILTER_KINDS, K.I_FILTER, "FILT_"),
    ("filter", "init"): (FILTER_INITS, K.I_FINIT, "FINIT_"),
    ("optimiser", "index_sampler"): (dv.INDEX_SAMPLERS, K.I_SAMPLER, "SAMPLER_"),
    ("optimiser", "dir_order"): (dv.DIR_ORDERS, K.I_DIRORDER, "DIR_"),
}
# the string options that are not a kernel code, and what they become instead
ENCODED_IN_PYTHON = {
    ("controller", "p1p6_sign"): "the float F_SIGN (P1P6_SIGNS)",
    ("window", "quadrature"): "the quadrature weights wq passed to the kernel",
    ("optimiser", "current_to_rand_bin_base"): "the variant's mutation (get_variant)",
    ("optimiser", "engine"): "the choice of this engine (dc_motor.closed_loop)",
}
# Variant codes: value v of MUTATIONS / CROSSOVERS has code K.MUT_<V> / K.CROSS_<V>.
VARIANT_CODED = {"mutation": (dv.MUTATIONS, K.I_MUT, "MUT_"), "crossover": (dv.CROSSOVERS, K.I_CROSS, "CROSS_")}
# the on-line NSGA-II / PSO of the registry the kernel runs; position = the kernel's ALGO_* code
MOO_ALGORITHMS = ("nsga2", "pso")
# configs resolved before the key existed: the reference then checks the next control only
_ABSENT_MEANS = {("window", "constraint_u_over"): CONSTRAINT_U_OVER.next, ("memory", "nds_count"): NDS_COUNTS.end,
                 ("optimiser", "index_sampler"): dv.INDEX_SAMPLERS.argsort,
                 ("optimiser", "dir_order"): dv.DIR_ORDERS.ranking}
# the string params of NSGA-II / PSO the kernel compares: param -> (its option list, its mopt slot,
# the prefix of the kernel's code constants), as KERNEL_CODED for the config's options
MOO_CODED: dict[str, tuple[tuple[str, ...], int, str]] = {
    "constraint_handling": (CONSTRAINT_HANDLING, K.M_CH, "CH_"),
    "form": (pso.FORMS, K.M_FORM, "FORM_"),
    "topology": (pso.TOPOLOGIES, K.M_TOPO, "TOPO_"),
    "leader": (pso.LEADERS, K.M_LEADER, "LEADER_"),
}


def encode_options(cfg: dict, variant: dict | None) -> tuple[np.ndarray, np.ndarray]:
    """(iopt (N_IOPT,) int64, fopt (N_FOPT,) float64) for :func:`dc_kernels.run_closed_loop`;
    ``variant`` None (NSGA-II, PSO): the DE variant's slots stay 0."""
    pl, ct, wn, o, mm, dc, fl = (cfg[k] for k in ("plant", "controller", "window", "optimiser", "memory",
                                                  "decision", "filter"))
    dt = pl["dt"]
    iopt = np.zeros(K.N_IOPT, np.int64)
    for (section, key), (values, slot, _) in KERNEL_CODED.items():
        given = cfg[section].get(key, _ABSENT_MEANS[section, key]) if (section, key) in _ABSENT_MEANS \
            else cfg[section][key]
        iopt[slot] = values.index(given)
    iopt[K.I_NP] = o["NP"]
    iopt[K.I_GMAX] = o["G_max"]
    iopt[K.I_NW] = int(round(wn["dw"] / dt))
    iopt[K.I_N] = int(round(pl["t_final"] / dt))
    iopt[K.I_CLIPU] = int(bool(pl["clip_u"]))
    iopt[K.I_MEM] = int(bool(mm["enabled"]))
    iopt[K.I_REEVAL] = int(bool(mm["reevaluate"]))
    iopt[K.I_NSEEDMAX] = int(np.floor(mm["seed_fraction"] * o["NP"]))
    iopt[K.I_CAP] = mm.get("cap", 0)
    fopt = np.zeros(K.N_FOPT)
    fopt[K.F_DT] = dt
    fopt[K.F_UINIT] = pl["u_initial"]
    fopt[K.F_KP] = ct["kp"]
    fopt[K.F_KD] = ct["kd"]
    fopt[K.F_WREF] = ct["w_ref"]
    fopt[K.F_SIGN] = P1P6_SIGNS[ct["p1p6_sign"]]
    fopt[K.F_UMIN] = ct["u_min"]
    fopt[K.F_UMAX] = ct["u_max"]
    fopt[K.F_CR] = o["CR"]
    fopt[K.F_W1], fopt[K.F_W2] = (float(w) for w in dc["weights"])
    fopt[K.F_ETA] = dc["eta"]
    fopt[K.F_ALPHA] = fl["alpha"]
    fopt[K.F_DIVERGE] = cfg["metrics"]["diverge_abs_error"]
    if variant is not None:
        var = dv.get_variant(variant["name"], o["current_to_rand_bin_base"])
        for attr, (values, slot, _) in VARIANT_CODED.items():
            iopt[slot] = values.index(getattr(var, attr))
        iopt[K.I_NIDX] = var.n_indices
        iopt[K.I_NEED_ORDER] = int(var.uses_best or var.uses_order)
        if o["NP"] < var.n_indices + 1:  # the reference raises in distinct_indices
            raise ValueError(f"need NP >= {var.n_indices + 1} for {var.n_indices} distinct indices, "
                             f"got NP = {o['NP']}")
        fopt[K.F_F] = float(variant["F"])
        fopt[K.F_K] = float(variant.get("K", 0.0))
    return iopt, fopt


def encode_moo_options(cfg: dict, algorithm: str, params: dict) -> np.ndarray:
    """mopt (N_MOPT,) float64 for :func:`dc_kernels.run_closed_loop_moo`: the settings the registry
    gives ``nsga2.nsga2_optimise`` / ``pso.pso_optimise`` (its dataclass defaults where ``params``
    is silent), the nulls resolved as the optimisers do: p_m = 1 / D, n_leaders = NP, no v_max
    limit (encoded as 0)."""
    from motorde.optimisers import registry  # settings exactly as the numpy optimisers get them

    s = registry.settings_for(algorithm, cfg, params)
    mopt = np.zeros(K.N_MOPT)
    mopt[K.M_ALGO] = MOO_ALGORITHMS.index(algorithm)
    mopt[K.M_GMAX] = s.G_max
    if algorithm == "nsga2":
        mopt[K.M_ETA_C], mopt[K.M_P_C], mopt[K.M_P_VAR], mopt[K.M_ETA_M] = s.eta_c, s.p_c, s.p_var, s.eta_m
        mopt[K.M_P_M] = 1.0 / K.D if s.p_m is None else s.p_m
    else:
        mopt[K.M_CHI], mopt[K.M_PHI1], mopt[K.M_PHI2] = s.chi, s.phi1, s.phi2
        mopt[K.M_VMAX] = 0.0 if s.v_max is None else s.v_max
        mopt[K.M_W0], mopt[K.M_W1] = s.w_start, s.w_end
        mopt[K.M_RANKING] = RANKINGS.index(s.ranking)
        mopt[K.M_LPW1], mopt[K.M_LPW2] = s.lp_weights
        mopt[K.M_LPETA] = s.lp_eta
    for name, (values, slot, _) in MOO_CODED.items():
        if hasattr(s, name):
            mopt[slot] = values.index(getattr(s, name))
    mopt[K.M_CAP] = s.NP if getattr(s, "n_leaders", None) is None else s.n_leaders
    return mopt


_LOADED: set = set()


def loaded(kernel, args: tuple) -> float:
    """Make ``kernel``'s machine code for the types of ``args`` ready (loaded from numba's cache,
    or compiled) and return the seconds that took: 0 after the first run of a process. A run's
    ``wall_seconds`` leaves it out, so that it is the run's own time (the first run of a process
    would otherwise carry the ~0.2-0.7 s of the cache load, docs/performance.md)."""
    # the callers pass fixed types but for the stream (a Generator or a state array): that is the key
    key = (kernel, type(args[0]))
    if key in _LOADED:
        return 0.0
    t = time.perf_counter()
    kernel.compile(tuple(numba.typeof(a) for a in args))
    _LOADED.add(key)
    return time.perf_counter() - t


def fast_closed_loop(cfg: dict, algorithm: str, variant: dict | None, seed: int,
                     base_seed: int, baseline: bool = False) -> ClosedLoopResult:
    """``dc_motor.closed_loop`` for algorithm "mde", "nsga2" or "pso", the whole loop in one
    compiled call.

    Same signature and the same ``ClosedLoopResult(row, arrays)`` as the reference. The kernel
    draws the optimiser stream inline and evaluates the population in lockstep (SIMD). For
    "mde", ``baseline=True`` runs the engine before that (the Generator called per draw,
    candidates one by one), for bench/bench_dc_motor.py: both give the same floats. (The
    baseline of "nsga2" and "pso" is the Python loop, ``dc_motor.closed_loop(..., whole_run=False)``.)
    """
    if algorithm != "mde" and algorithm not in MOO_ALGORITHMS:
        raise ValueError(f"the numba engine runs algorithms mde, {', '.join(MOO_ALGORITHMS)}, got {algorithm!r}")
    if baseline and algorithm != "mde":
        raise ValueError("baseline=True is the Generator-drawn MDE engine; for nsga2 / pso use "
                         "dc_motor.closed_loop(..., whole_run=False)")
    t0 = time.perf_counter()
    pl, ct, wn = cfg["plant"], cfg["controller"], cfg["window"]
    dt = pl["dt"]
    n = int(round(pl["t_final"] / dt))
    nw = int(round(wn["dw"] / dt))
    iopt, fopt = encode_options(cfg, variant if algorithm == "mde" else None)
    rng = run_generator(base_seed, seed, STREAM_OPTIMISER)
    noise_rng = run_generator(base_seed, seed, STREAM_NOISE)
    z = noise_rng.standard_normal((n + 1, 3))
    noise_std = np.asarray(pl["noise_std"], float)
    p_min = np.asarray(cfg["bounds"]["p_min"], float)
    p_max = np.asarray(cfg["bounds"]["p_max"], float)
    u_lo, u_hi = ct["u_min"], ct["u_max"]
    span = p_max - p_min
    scale = np.concatenate([[u_hi - u_lo] * 2, span, span]).astype(float)
    t = np.arange(n + 1) * dt
    p_true = np.ascontiguousarray(true_parameters(t, pl["drift"], pl["load"], tuple(pl["load_window"])))
    wq = quadrature_weights(nw, dt, wn["quadrature"])
    stream = rng if baseline else K.pcg_state(rng)
    x0 = np.asarray(pl["x0"], float)
    if algorithm == "mde":
        args = (stream, iopt, fopt, x0, z, noise_std, p_true, p_min, p_max, wq, scale, not baseline)
        t0 += loaded(K.run_closed_loop, args)
        out = K.run_closed_loop(*args)
    else:
        mopt = encode_moo_options(cfg, algorithm, (variant or {}).get("params", {}))
        args = (stream, iopt, fopt, mopt, x0, z, noise_std, p_true, p_min, p_max, wq, scale)
        t0 += loaded(K.run_closed_loop_moo, args)
        out = K.run_closed_loop_moo(*args)
    x, y, u, p_applied, p_raw, win_arr, front_X, front_J, n_eval, diverged, fronts = out
    if not baseline:
        K.set_pcg_state(rng, stream)
    win = {name: win_arr[i].copy() for i, name in
           enumerate(("J1", "J2", "n_front", "n_feasible", "chosen_feasible"))}

    return summarise_run(cfg, algorithm, t, x, y, u, p_applied, p_raw, p_true, win, front_X, front_J,
                         n_eval, diverged, t0, window_fronts=fronts)
