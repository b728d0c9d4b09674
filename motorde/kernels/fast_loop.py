"""The compiled engine of ``dc_motor.closed_loop`` for algorithm "mde" (``optimiser.engine: numba``).

:func:`fast_closed_loop` maps the resolved config onto the integer/float option codes of
:mod:`motorde.kernels.dc_kernels`, draws the measurement noise, calls the whole-run kernel and
builds the same :class:`~motorde.experiments.dc_motor.ClosedLoopResult` (row keys, array names
and shapes) as the numpy reference.

Every option of ``dc_motor.SCHEMA`` is compiled, ``window.constraint_u_over: window`` (g1/g2 at
every window sample, ``dc_window.control_range``) included; there is no fallback to numpy inside
a run. (``dc_motor.closed_loop`` may still route some options to numpy before calling this.)

Randomness: the optimiser stream is the run's ``numpy.random.Generator`` (``run_generator(...,
STREAM_OPTIMISER)``) handed to the kernel, which draws from it in the reference's order and
shapes; the noise stream (``STREAM_NOISE``) is drawn up front as one (n+1, 3) block of standard
normals, which is the same sequence the reference draws three at a time. The fast and the numpy
engine therefore see the same random numbers; their trajectories separate only when a
last-bit difference of J1/J2 (einsum's summation order) flips a comparison.
"""
from __future__ import annotations

import time

import numpy as np

from motorde.controllers.inverse_dynamics import ACCELERATION_ESTIMATES, P1P6_SIGNS
from motorde.core.seeding import STREAM_NOISE, STREAM_OPTIMISER, run_generator
from motorde.kernels import dc_kernels as K
from motorde.optimisers import de_variants as dv
from motorde.optimisers.selection import SURVIVAL, TIE_RULES
from motorde.plants.dc_motor import true_parameters
from motorde.problems.dc_window import quadrature_weights
from motorde.experiments.dc_motor import summarise_run

_MUTATIONS = {dv._rand_1: K.MUT_RAND1, dv._best_1: K.MUT_BEST1, dv._current_to_rand_1: K.MUT_CTR,
              dv._current_to_best_1: K.MUT_CTB, dv._rand_2_dir: K.MUT_RAND2DIR}
_CROSSOVERS = {"bin": K.CROSS_BIN, "exp": K.CROSS_EXP, "none": K.CROSS_NONE}
FILTERS = ("ema", "two_tap", "none")  # same order as dc_motor.FILTERS and K.FILT_*


def encode_options(cfg: dict, variant: dict) -> tuple[np.ndarray, np.ndarray]:
    """(iopt (N_IOPT,) int64, fopt (N_FOPT,) float64) for :func:`dc_kernels.run_closed_loop`."""
    pl, ct, wn, o, mm, dc, fl = (cfg[k] for k in ("plant", "controller", "window", "optimiser", "memory",
                                                  "decision", "filter"))
    dt = pl["dt"]
    var = dv.get_variant(variant["name"], o["current_to_rand_bin_base"])
    iopt = np.zeros(K.N_IOPT, np.int64)
    iopt[K.I_NP] = o["NP"]
    iopt[K.I_GMAX] = o["G_max"]
    iopt[K.I_NW] = int(round(wn["dw"] / dt))
    iopt[K.I_N] = int(round(pl["t_final"] / dt))
    iopt[K.I_TIMING] = ("current", "delayed").index(ct["timing"])
    iopt[K.I_ACC] = ACCELERATION_ESTIMATES.index(ct["acceleration"])
    iopt[K.I_CLIPU] = int(bool(pl["clip_u"]))
    iopt[K.I_CONSTRAINT_U] = ("applied", "raw").index(wn["constraint_u"])
    iopt[K.I_BOUNDS] = dv.BOUNDS_HANDLING.index(o["bounds_handling"])
    iopt[K.I_VIOL] = ("count", "magnitude").index(o["violation_measure"])
    iopt[K.I_RANKING] = ("lp", "j1").index(o["ranking"])
    iopt[K.I_TIE] = TIE_RULES.index(o["tie_rule"])
    iopt[K.I_SURVIVAL] = SURVIVAL.index(o["survival"])
    iopt[K.I_MUT] = _MUTATIONS[var.mutate]
    iopt[K.I_CROSS] = _CROSSOVERS[var.crossover]
    iopt[K.I_NIDX] = var.n_indices
    iopt[K.I_NEED_ORDER] = int(var.uses_best or var.uses_order)
    iopt[K.I_MEM] = int(bool(mm["enabled"]))
    iopt[K.I_REEVAL] = int(bool(mm["reevaluate"]))
    iopt[K.I_NSEEDMAX] = int(np.floor(mm["seed_fraction"] * o["NP"]))
    iopt[K.I_SEEDPREV] = ("filtered", "raw").index(mm["seed_previous"])
    iopt[K.I_RULE] = ("lp", "min_j1").index(dc["rule"])
    iopt[K.I_SET] = ("archive", "population").index(dc["set"])
    iopt[K.I_FILTER] = FILTERS.index(fl["kind"])
    iopt[K.I_FINIT] = ("first", "zero").index(fl["init"])
    # absent in configs resolved before the key existed: the reference then checks "next" only
    iopt[K.I_UOVER] = ("next", "window").index(wn.get("constraint_u_over", "next"))
    if o["NP"] < var.n_indices + 1:  # the reference raises in distinct_indices
        raise ValueError(f"need NP >= {var.n_indices + 1} for {var.n_indices} distinct indices, "
                         f"got NP = {o['NP']}")
    fopt = np.zeros(K.N_FOPT)
    fopt[K.F_DT] = dt
    fopt[K.F_UINIT] = pl["u_initial"]
    fopt[K.F_KP] = ct["kp"]
    fopt[K.F_KD] = ct["kd"]
    fopt[K.F_WREF] = ct["w_ref"]
    fopt[K.F_SIGN] = P1P6_SIGNS[ct["p1p6_sign"]]
    fopt[K.F_UMIN] = ct["u_min"]
    fopt[K.F_UMAX] = ct["u_max"]
    fopt[K.F_F] = float(variant["F"])
    fopt[K.F_K] = float(variant.get("K", 0.0))
    fopt[K.F_CR] = o["CR"]
    fopt[K.F_W1], fopt[K.F_W2] = (float(w) for w in dc["weights"])
    fopt[K.F_ETA] = dc["eta"]
    fopt[K.F_ALPHA] = fl["alpha"]
    fopt[K.F_DIVERGE] = cfg["metrics"]["diverge_abs_error"]
    return iopt, fopt


def fast_closed_loop(cfg: dict, algorithm: str, variant: dict | None, seed: int, base_seed: int):
    """``dc_motor.closed_loop`` for algorithm "mde", the whole loop in one compiled call.

    Same signature and the same ``ClosedLoopResult(row, arrays)`` as the reference.
    """
    if algorithm != "mde":
        raise ValueError(f"the numba engine runs algorithm 'mde' only, got {algorithm!r}")
    t0 = time.perf_counter()
    pl, ct, wn = cfg["plant"], cfg["controller"], cfg["window"]
    dt = pl["dt"]
    n = int(round(pl["t_final"] / dt))
    nw = int(round(wn["dw"] / dt))
    iopt, fopt = encode_options(cfg, variant)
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
    x, y, u, p_applied, p_raw, win_arr, front_X, front_J, n_eval, diverged = K.run_closed_loop(
        rng, iopt, fopt, np.asarray(pl["x0"], float), z, noise_std, p_true, p_min, p_max, wq, scale)
    win = {name: win_arr[i].copy() for i, name in
           enumerate(("J1", "J2", "n_front", "n_feasible", "chosen_feasible"))}

    return summarise_run(cfg, algorithm, t, x, y, u, p_applied, p_raw, p_true, win, front_X, front_J,
                         n_eval, diverged, t0)
