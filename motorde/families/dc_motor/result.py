"""The result of one DC-motor closed loop, shared by both engines.

``loop.closed_loop`` (numpy reference) and ``fast.fast_closed_loop`` (numba)
simulate Algorithm 1 in their own way and both end in :func:`summarise_run`, so the runs.csv row
and the per-run arrays have one definition: same keys, same array names and shapes.
"""
from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np


@dataclass
class ClosedLoopResult:
    """row: the runs.csv result columns of one run; arrays: the per-run arrays (saved as .npz)."""

    row: dict
    arrays: dict


def mean_of_finite(values: np.ndarray) -> float:
    """Mean over the windows that ran (NaN entries are windows after a divergence); NaN if none ran."""
    finite = values[np.isfinite(values)]
    return float(finite.mean()) if finite.size else float("nan")


def summarise_run(cfg: dict, algorithm: str, t: np.ndarray, x: np.ndarray, y: np.ndarray, u: np.ndarray,
                  p_applied: np.ndarray, p_raw: np.ndarray, p_true: np.ndarray, win: dict[str, np.ndarray],
                  front_X: np.ndarray, front_J: np.ndarray, n_eval: int, diverged: bool,
                  t0: float, window_fronts: np.ndarray | None = None,
                  error: np.ndarray | None = None) -> ClosedLoopResult:
    """The runs.csv row and the per-run arrays of one closed loop (shared by both engines).

    t: (n+1,); x, y: (n+1, 3) true and measured states; u: (n+1,); p_applied, p_raw, p_true:
    (n+1, 6); win: per-window diagnostics, each (n - dw/dt,); front_X (k, 6), front_J (k, 2);
    window_fronts (sum of win["n_front"], 2): every window's front J1, J2 back to back, kept as
    float32 (plotting precision, half the bytes) in ``window_front_J``. error (n+1,): the tracking
    error r - x_out of another plant (the generic on-line family); None: the motor's w_r - x2.

    ``wall_seconds`` is the run's own time, from ``t0`` (the engine's start of the run: option
    encoding, the noise draw) to this row: the closed loop and this summary. Not in it: loading the
    compiled kernels' machine code in a new process (``dc_motor_fast.loaded``, ~0.2-0.7 s once per
    process), the npz packing and the storage of the run (docs/performance.md).
    """
    ct = cfg["controller"]
    dt = cfg["plant"]["dt"]
    n = t.shape[0] - 1
    nw = int(round(cfg["window"]["dw"] / dt))
    n_win = max(n - nw, 0)
    k0 = int(np.ceil(cfg["metrics"]["t_start"] / dt - 1e-9))
    abs_err = np.abs(ct["w_ref"] - x[k0:, 1]) if error is None else np.abs(error[k0:])
    if diverged:
        mean_e = max_e = std_e = float("inf")
    else:
        mean_e, max_e, std_e = float(abs_err.mean()), float(abs_err.max()), float(abs_err.std())
    uk = u[nw + 1:][np.isfinite(u[nw + 1:])]
    oracle = algorithm in ("oracle", "nominal")  # no optimiser: no front, no choice (dc_motor.BASELINES)
    row = {
        "mean_abs_error": mean_e,
        "max_abs_error": max_e,
        "std_abs_error": std_e,
        "n_error_samples": int(abs_err.size),
        "mean_nds": float("nan") if oracle else mean_of_finite(win["n_front"]),
        "u_min": float(uk.min()) if uk.size else float("nan"),
        "u_max": float(uk.max()) if uk.size else float("nan"),
        "u_violations": int(((uk > ct["u_max"]) | (uk < ct["u_min"])).sum()),
        "infeasible_choices": 0 if oracle else int(np.nansum(1.0 - win["chosen_feasible"])),
        "diverged": bool(diverged),
        "n_evaluations": int(n_eval),
        "wall_seconds": time.perf_counter() - t0,
    }
    arrays = {"t": t, "x": x, "y": y, "u": u, "p_applied": p_applied, "p_raw": p_raw, "p_true": p_true,
              "window_t": t[nw + 1: n + 1] if n_win else np.empty(0),
              "front_X": front_X, "front_J": front_J, **{f"window_{k}": v for k, v in win.items()},
              "window_front_J": (np.empty((0, 2)) if window_fronts is None else window_fronts).astype(np.float32)}
    return ClosedLoopResult(row, arrays)
