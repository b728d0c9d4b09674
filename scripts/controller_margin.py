"""How much controller-parameter error the sampled inverse-dynamics loop tolerates.

The oracle closed loop of Algorithm 1 (current timing, model acceleration, derived sign), but
with the controller given a *scaled* true parameter vector p_bar = s * p(t). Prints mean |e| over
t in [0.1, 3] s (inf = diverged) for scalings of p2 alone and of the two parameter groups that a
50 ms window cannot tell apart: mechanical (p1, p2, p6) by a, electrical (p3, p4, p5) by b.

    python scripts/controller_margin.py
"""
from __future__ import annotations

import numpy as np

from motorde.controllers.inverse_dynamics import W_REF, acceleration_estimate, control
from motorde.plants.dc_motor import euler_step, true_parameters

DT, N, NW = 0.005, 600, 10


def mean_abs_error(scale: np.ndarray) -> float:
    P = true_parameters(np.arange(N + 1) * DT)
    x, u, errs = np.zeros(3), 20.0, []
    for k in range(N):
        x = euler_step(x, u, P[k], DT)
        if not np.isfinite(x).all() or abs(W_REF - x[1]) > 1000:
            return float("inf")
        if k >= 19:
            errs.append(abs(W_REF - x[1]))
        if k < NW:
            continue
        pb = (P[k + 1] * scale)[None]
        u = control(x, pb, acceleration_estimate("model", x, pb, x2_prev=0.0, dt=DT, p_true=P[k + 1]))[0]
    return float(np.mean(errs))


def main() -> None:
    print("p2 alone scaled by r:")
    for r in (0.5, 0.8, 0.9, 1.0, 1.1, 1.3, 2.0):
        s = np.ones(6)
        s[1] = r
        print(f"  r = {r:.1f}: mean |e| = {mean_abs_error(s):.4f}")
    print("groups: mechanical (p1, p2, p6) by a, electrical (p3, p4, p5) by b")
    for a in (0.3, 0.5, 0.8, 1.0, 2.0):
        cells = [f"b={b:.1f}: {mean_abs_error(np.array([a, a, b, b, b, a])):.4f}" for b in (0.8, 1.0, 1.2)]
        print(f"  a = {a:.1f}: " + "  ".join(cells))


if __name__ == "__main__":
    main()
