"""Benchmark: the generic on-line family (``family: online``) on its two engines, for the pendulum
of examples/pendulum_plugin.

Usage: ``python bench/bench_online.py [--repeats 5] [--t-final 2.0] [--variant rand/1/bin]``

Measured in one process, under the same machine load: one closed-loop run of the example's
config (its MDE settings, seed 0) with ``optimiser.engine: numpy`` (the plugin's vectorised
functions) and ``numba`` (the compiled window loop of ``kernels/online.py`` around the plugin's
jit functions, the optimiser itself numpy), alternating the two ``--repeats`` times after one
warm-up run each (the compile of the loop around this plant and controller, once per process, is
timed apart). Printed: median / min / max wall time of each, the ratio numpy / numba of the
medians, the windows per second, and how far the two engines' results are apart (they agree up
to the order of the sums, so the closed loops may part after many windows). Needs sympy (the
plugin's model); nothing is written.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))  # _common, when run as a script
from _common import ROOT, machine, summary  # noqa: E402

EXAMPLE = ROOT / "examples" / "pendulum_plugin"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--t-final", type=float, default=2.0, help="simulated seconds per run (the example's: 4)")
    ap.add_argument("--variant", default="rand/1/bin", help="the example's DE variant to run")
    args = ap.parse_args()

    sys.path.insert(0, str(EXAMPLE))  # the plugin without installing it: importing registers it
    from motorde.core import plugins
    from motorde.families.online.family import execute
    from motorde.runner.runner import plan

    plugins.load(["pendulum_plugin"])
    cfgs, spec = {}, None
    for engine in ("numpy", "numba"):
        point, specs = plan(EXAMPLE / "pendulum.yaml", sets=[f"plant.t_final={args.t_final}",
                                                             f"optimiser.engine={engine}"])[0]
        cfgs[engine] = point.cfg
        spec = next(s for s in specs if s.variant["name"] == args.variant and s.seed == 0)

    def once(engine: str) -> tuple[float, dict]:
        t0 = time.perf_counter()
        row, _ = execute(cfgs[engine], spec.algorithm, spec.variant, spec.seed)
        return time.perf_counter() - t0, row

    t_compile = once("numba")[0] - once("numba")[0]  # the first call compiles the loop, the second does not
    once("numpy")
    times: dict[str, list[float]] = {"numpy": [], "numba": []}
    rows = {}
    for _ in range(args.repeats):
        for engine in ("numpy", "numba"):
            dt, rows[engine] = once(engine)
            times[engine].append(dt)
    windows = int(round((args.t_final - cfgs["numpy"]["window"]["dw"]) / cfgs["numpy"]["plant"]["dt"]))
    s = {e: summary(v) for e, v in times.items()}
    print(f"pendulum, {args.variant} seed 0, t_final {args.t_final:g} s ({windows} windows), NP "
          f"{cfgs['numpy']['optimiser']['NP']}, G_max {cfgs['numpy']['optimiser']['G_max']}; machine {machine()}")
    for e in ("numpy", "numba"):
        print(f"  {e:5s}: median {s[e]['median_s']:.3f} s (min {s[e]['min_s']:.3f}, max {s[e]['max_s']:.3f}, "
              f"{s[e]['repeats']} runs), {windows / s[e]['median_s']:.0f} windows/s")
    print(f"  numpy / numba: {s['numpy']['median_s'] / s['numba']['median_s']:.2f}x (medians); the loop's compile "
          f"~{t_compile:.2f} s once per process")
    a, b = rows["numpy"]["mean_abs_error"], rows["numba"]["mean_abs_error"]
    print(f"  mean_abs_error numpy {a:.6g}, numba {b:.6g} (relative difference {abs(a - b) / max(abs(a), 1e-300):.2g}); "
          f"evaluations {rows['numpy']['n_evaluations']} and {rows['numba']['n_evaluations']}")


if __name__ == "__main__":
    main()
