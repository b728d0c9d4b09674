"""Benchmark: one Exp-4 closed-loop run (NSGA-II, PSO), numba-evaluated window problem vs numpy.

Usage: ``python benchmarks/bench_exp4.py [--repeats 3] [--t-final 3.0] [--out results/bench.json]``

configs/exp4.yaml as configured (NP = 25, G_max = 50, no memory), run 0 of its base seed. Both
engines run the same optimiser code (numpy); ``optimiser.engine: numba`` only moves the window
problem's J and G into the compiled kernel of ``motorde.kernels.dc_kernels``. Measured in the
same process, after a warm-up that loads the JIT cache:

* numba: median / min / max over ``--repeats`` runs;
* numpy: one run (it is the slow one; repeating it would dominate ``make bench``).

Figures go to ``results/bench.json`` under ``"exp4"`` (read, update that key, write back).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))  # _common, when run as a script
from _common import BENCH_JSON, ROOT, machine, merge_json, summary  # noqa: E402

from motorde.experiments import dc_motor as dm  # noqa: E402
from motorde.experiments.config import resolve_config  # noqa: E402

SEED = 0


def exp4_cfg(engine: str, t_final: float) -> dict:
    """The resolved configs/exp4.yaml with ``optimiser.engine`` and ``plant.t_final`` set."""
    raw = yaml.safe_load((ROOT / "configs" / "exp4.yaml").read_text())
    raw["plant"] = {**raw["plant"], "t_final": t_final}
    cfg = resolve_config(raw)
    cfg["optimiser"]["engine"] = engine
    return cfg


def one_run(cfg: dict, algorithm: str) -> tuple[float, dict]:
    """(wall seconds, row) of run ``SEED``, the variant built as the dc_motor family does."""
    entry = next(a for a in cfg["algorithms"] if a["name"] == algorithm)
    variant = {**entry["variants"][0], "params": entry.get("params", {})}
    t0 = time.perf_counter()
    res = dm.closed_loop(cfg, algorithm, variant, SEED, cfg["base_seed"])
    return time.perf_counter() - t0, res.row


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--t-final", type=float, default=3.0)
    ap.add_argument("--out", type=Path, default=BENCH_JSON)
    args = ap.parse_args(argv)
    load0 = machine()
    one_run(exp4_cfg("numba", 0.1), "nsga2")  # warm-up: numba import and cache load, not timed

    figures: dict = {"config": {"file": "configs/exp4.yaml", "seed": SEED, "t_final": args.t_final}}
    print(f"\nExp 4 closed loop (configs/exp4.yaml, t_f = {args.t_final:g} s, run {SEED})")
    print(f"{'algorithm':<10}{'engine':<8}{'median s':>10}{'min s':>9}{'max s':>9}{'reps':>6}{'evals/s':>11}"
          f"{'mean_abs_error':>16}")
    for alg in ("nsga2", "pso"):
        out = {}
        for engine, reps in (("numba", args.repeats), ("numpy", 1)):
            times, rows = [], []
            for _ in range(reps):
                t, row = one_run(exp4_cfg(engine, args.t_final), alg)
                times.append(t)
                rows.append(row)
            s = summary(times)
            s.update(n_evaluations=rows[-1]["n_evaluations"], evals_per_s=rows[-1]["n_evaluations"] / s["median_s"],
                     mean_abs_error=rows[-1]["mean_abs_error"], diverged=rows[-1]["diverged"])
            out[engine] = s
            print(f"{alg:<10}{engine:<8}{s['median_s']:>10.2f}{s['min_s']:>9.2f}{s['max_s']:>9.2f}{reps:>6}"
                  f"{s['evals_per_s']:>11.0f}{s['mean_abs_error']:>16.9f}")
        out["speedup"] = out["numpy"]["median_s"] / out["numba"]["median_s"]
        # the same random numbers in both engines; only J1/J2's summation order differs, so the
        # runs agree unless a last-bit difference flips a comparison
        out["same_mean_abs_error"] = out["numpy"]["mean_abs_error"] == out["numba"]["mean_abs_error"]
        print(f"{alg:<10}speed-up numpy/numba x{out['speedup']:.1f}; same mean_abs_error: "
              f"{out['same_mean_abs_error']}")
        figures[alg] = out
    figures["machine"] = {"at_start": load0, "at_end": machine()}
    merge_json(args.out, "exp4", figures)
    print(f"wrote {args.out} [exp4]")
    return figures


if __name__ == "__main__":
    main()
