"""Benchmark: one Exp-4 closed-loop run (NSGA-II, PSO), compiled whole against the engine it replaced.

Usage: ``python bench/bench_exp4.py [--repeats 5] [--baseline-repeats 2] [--t-final 3.0]
[--no-numpy] [--out results/bench.json]``

configs/exp4.yaml as configured (NP = 25, G_max = 50, no memory), run 0 of its base seed, three
engines in the same process, after a warm-up that loads the JIT cache:

* compiled: ``optimiser.engine: numba``, the whole on-line loop in one call
  (``dc_kernels.run_closed_loop_moo``); median / min / max over ``--repeats`` runs;
* baseline: the engine before it, ``closed_loop(..., whole_run=False)``: the numpy NSGA-II / PSO
  in the Python loop around the compiled window problem (``--baseline-repeats`` runs);
* numpy: the reference, one run (the slow one; ``--no-numpy`` skips it).

The compiled and baseline runs alternate, so both see the same load on a shared machine; the
ratio is the figure to trust there. The compiled engine must give the baseline's row, every
column (``same_row_as_baseline``). Figures go to ``results/bench.json`` under ``"exp4"`` (read,
update that key, write back).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))  # _common, when run as a script
from _common import BENCH_JSON, ROOT, machine, merge_json, summary  # noqa: E402

from motorde.families.dc_motor import loop as dm  # noqa: E402
from motorde.runner.config import resolve_config  # noqa: E402

SEED = 0
ENGINES = ("compiled", "baseline", "numpy")


def exp4_cfg(engine: str, t_final: float) -> dict:
    """The resolved configs/exp4.yaml with ``optimiser.engine`` and ``plant.t_final`` set."""
    raw = yaml.safe_load((ROOT / "configs" / "exp4.yaml").read_text())
    raw["plant"] = {**raw["plant"], "t_final": t_final}
    cfg = resolve_config(raw)
    cfg["optimiser"]["engine"] = engine
    return cfg


def one_run(engine: str, t_final: float, algorithm: str) -> tuple[float, float, dict]:
    """(wall s, CPU s, row) of run ``SEED`` on ``engine`` (one of ENGINES), the variant built as
    the dc_motor family does."""
    cfg = exp4_cfg("numpy" if engine == "numpy" else "numba", t_final)
    entry = next(a for a in cfg["algorithms"] if a["name"] == algorithm)
    variant = {**entry["variants"][0], "params": entry.get("params", {})}
    t0, c0 = time.perf_counter(), time.process_time()
    res = dm.closed_loop(cfg, algorithm, variant, SEED, cfg["base_seed"], whole_run=engine != "baseline")
    return time.perf_counter() - t0, time.process_time() - c0, res.row


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--baseline-repeats", type=int, default=2)
    ap.add_argument("--t-final", type=float, default=3.0)
    ap.add_argument("--no-numpy", action="store_true", help="skip the numpy reference run")
    ap.add_argument("--out", type=Path, default=BENCH_JSON)
    args = ap.parse_args(argv)
    load0 = machine()
    for alg in ("nsga2", "pso"):  # warm-up: numba import and cache load, not timed
        one_run("compiled", 0.1, alg)
        one_run("baseline", 0.1, alg)

    figures: dict = {"config": {"file": "configs/exp4.yaml", "seed": SEED, "t_final": args.t_final}}
    print(f"\nExp 4 closed loop (configs/exp4.yaml, t_f = {args.t_final:g} s, run {SEED})")
    print(f"{'algorithm':<10}{'engine':<10}{'median s':>10}{'min s':>9}{'max s':>9}{'cpu s':>8}{'reps':>6}"
          f"{'evals/s':>11}{'mean_abs_error':>16}")
    reps = {"compiled": args.repeats, "baseline": args.baseline_repeats, "numpy": 0 if args.no_numpy else 1}
    for alg in ("nsga2", "pso"):
        times: dict[str, list] = {e: [] for e in ENGINES}
        rows: dict[str, dict] = {}
        for r in range(max(reps.values())):  # interleaved: the engines share the machine's load
            for engine in ENGINES:
                if r < reps[engine]:
                    wall, cpu, rows[engine] = one_run(engine, args.t_final, alg)
                    times[engine].append((wall, cpu))
        out: dict = {}
        for engine in (e for e in ENGINES if times[e]):
            s = summary([w for w, _ in times[engine]])
            s["cpu_median_s"] = summary([c for _, c in times[engine]])["median_s"]
            row = rows[engine]
            s.update(n_evaluations=row["n_evaluations"], evals_per_s=row["n_evaluations"] / s["median_s"],
                     mean_abs_error=row["mean_abs_error"], diverged=row["diverged"])
            out[engine] = s
            print(f"{alg:<10}{engine:<10}{s['median_s']:>10.3f}{s['min_s']:>9.3f}{s['max_s']:>9.3f}"
                  f"{s['cpu_median_s']:>8.3f}{s['repeats']:>6}{s['evals_per_s']:>11.0f}{s['mean_abs_error']:>16.9f}")
        strip = lambda row: {k: v for k, v in row.items() if k != "wall_seconds"}  # noqa: E731
        out["speedup_vs_baseline"] = out["baseline"]["median_s"] / out["compiled"]["median_s"]
        out["cpu_speedup_vs_baseline"] = out["baseline"]["cpu_median_s"] / out["compiled"]["cpu_median_s"]
        out["same_row_as_baseline"] = strip(rows["compiled"]) == strip(rows["baseline"])
        line = (f"{alg:<10}compiled vs baseline x{out['speedup_vs_baseline']:.1f} wall, "
                f"x{out['cpu_speedup_vs_baseline']:.1f} cpu; same row: {out['same_row_as_baseline']}")
        if "numpy" in out:
            out["speedup_vs_numpy"] = out["numpy"]["median_s"] / out["compiled"]["median_s"]
            # the numpy reference sums J1/J2 in einsum's order: equal unless a last bit flips a comparison
            out["same_mean_abs_error_as_numpy"] = out["numpy"]["mean_abs_error"] == out["compiled"]["mean_abs_error"]
            line += (f"; vs numpy x{out['speedup_vs_numpy']:.1f}, same mean_abs_error: "
                     f"{out['same_mean_abs_error_as_numpy']}")
        print(line)
        figures[alg] = out
    figures["machine"] = {"at_start": load0, "at_end": machine()}
    merge_json(args.out, "exp4", figures)
    print(f"wrote {args.out} [exp4]")
    return figures


if __name__ == "__main__":
    main()
