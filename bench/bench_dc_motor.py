"""Benchmark: one DC-motor closed-loop run, numba engine vs the numpy reference.

Usage: ``python bench/bench_dc_motor.py [--repeats 7] [--quick] [--no-compile] [--no-scaling]``

Measured in the same process (same machine load):

* the numba engine ("simd": the optimiser stream drawn inline, the population evaluated in
  lockstep), the same engine on the index sampler before issue 26 ("argsort":
  ``optimiser.index_sampler: argsort``, the NP x NP uniform block, another random stream) and the
  engine before round 2 ("baseline": ``fast_closed_loop(baseline=True)``, the Generator called per
  draw, candidates one by one), exp1 defaults (current-to-rand/1, F = 0.5, K = 0.4), full horizon
  t_f = 3 s, after JIT warm-up: ``--repeats`` runs of each, alternating baseline / argsort / simd
  so that all see the same load; median / min / max, CPU time, their ratios, and whether the
  baseline's and the simd engine's results are identical (they must be: same sampler);
* the numpy engine on the same run, once (``--quick``: a t_f = 0.6 s run, scaled up by the ratio
  of windows, which is stated in the output);
* the ratio numpy / simd and the evaluations per second of each;
* JIT compile time, each in a fresh subprocess: "cold" with an empty ``NUMBA_CACHE_DIR`` (a real
  compile), "warm" with that directory filled (numba's on-disk cache is loaded);
* scaling of the numba engine with NP (10, 25, 50), G_max (25, 50, 100) and the window length
  dw (0.025, 0.05, 0.1 s) on a shortened horizon t_f = 1.0 s. Runs can diverge (half of the
  seeds do with the defaults, in both engines), which shortens them, so the table also gives the
  time per evaluation, which does not depend on where a run stops.

Figures are merged into ``results/bench.json`` under the key ``"dc_motor"`` (read, update that
key, write back, so other benchmarks keep theirs).
"""
from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # _common, when run as a script
from _common import BENCH_JSON, merge_json, probe_in_fresh_interpreters  # noqa: E402

from motorde.core.schema import resolve  # noqa: E402
from motorde.families.dc_motor import loop as dm  # noqa: E402
from motorde.families.dc_motor.fast import fast_closed_loop  # noqa: E402
VARIANT = {"name": "current-to-rand/1", "F": 0.5, "K": 0.4}
BASE_SEED = 2017
SEED = 0  # a run that does not diverge with the defaults, so it covers all 590 windows
TARGET_S = 0.1  # issues 15 and 26: one Exp 1 run on one core (issue 6 asked for 0.5 s)

_COMPILE_PROBE = r"""
import json, time
t0 = time.perf_counter()
from motorde.core.schema import resolve
from motorde.families.dc_motor import loop as dm
import motorde.families.dc_motor.fast  # loads numba and the kernels
t_import = time.perf_counter() - t0
cfg = resolve(dm.SCHEMA, {"plant": {"t_final": 0.1}})
v = {"name": "current-to-rand/1", "F": 0.5, "K": 0.4}
t1 = time.perf_counter(); dm.closed_loop(cfg, "mde", v, 0, 1); first = time.perf_counter() - t1
t2 = time.perf_counter(); dm.closed_loop(cfg, "mde", v, 0, 1); second = time.perf_counter() - t2
print(json.dumps({"import_s": t_import, "first_call_s": first, "second_call_s": second}))
"""


def _cfg(engine: str, **sections) -> dict:
    cfg = resolve(dm.SCHEMA, sections)
    cfg["optimiser"]["engine"] = engine
    return cfg


def _run_baseline(cfg: dict, algorithm: str, variant: dict, seed: int, base_seed: int):
    return fast_closed_loop(cfg, algorithm, variant, seed, base_seed, baseline=True)


def _one(run, cfg: dict, seed: int, times: list, cpu: list, rows: list):
    c0, t0 = time.process_time(), time.perf_counter()
    res = run(cfg, "mde", VARIANT, seed, BASE_SEED)
    times.append(time.perf_counter() - t0)
    cpu.append(time.process_time() - c0)
    rows.append(res.row)
    return res


def _figures(times: list, cpu: list, rows: list, res) -> dict:
    t = np.asarray(times)
    repeats = len(times)
    n_eval = rows[-1]["n_evaluations"]
    n_windows = int(np.isfinite(res.arrays["window_J1"]).sum())
    # CPU time as well as wall time: the machine is shared, and CPU time is what other
    # processes inflate least
    return {"median_s": float(np.median(t)), "min_s": float(t.min()), "max_s": float(t.max()),
            "cpu_median_s": float(np.median(cpu)),
            "repeats": repeats, "n_evaluations": int(n_eval), "n_windows": n_windows,
            "evals_per_s": float(n_eval / np.median(t)), "us_per_eval": float(1e6 * np.median(t) / n_eval),
            "diverged": bool(rows[-1]["diverged"]), "mean_abs_error": float(rows[-1]["mean_abs_error"])}


def _timed_runs(cfg: dict, repeats: int, seed: int = SEED, run=dm.closed_loop) -> dict:
    times, cpu, rows = [], [], []
    for _ in range(repeats):
        res = _one(run, cfg, seed, times, cpu, rows)
    return _figures(times, cpu, rows, res)


def _side_by_side(cfg: dict, repeats: int) -> tuple[dict, dict, dict, bool]:
    """Baseline, argsort and simd engine alternately, ``repeats`` times each; -> (baseline, argsort,
    simd, baseline identical to simd)."""
    old = {**cfg, "optimiser": {**cfg["optimiser"], "index_sampler": "argsort"}}
    engines = (("baseline", _run_baseline, cfg), ("argsort", dm.closed_loop, old), ("simd", dm.closed_loop, cfg))
    acc = {name: ([], [], []) for name, _, _ in engines}
    last = {}
    for _ in range(repeats):
        for name, run, c in engines:
            last[name] = _one(run, c, SEED, *acc[name])
    same = all(np.array_equal(last["baseline"].arrays[k], last["simd"].arrays[k], equal_nan=True)
               for k in last["baseline"].arrays)
    return (*(_figures(*acc[n], last[n]) for n, _, _ in engines), same)


def _compile_times() -> dict:
    """First-call time in fresh interpreters: empty cache dir (cold), then the filled one (warm)."""
    out = probe_in_fresh_interpreters(_COMPILE_PROBE)
    for r in out.values():
        # the probe's run is tiny; subtract its steady-state time to isolate the compile / load
        r["jit_s"] = max(r["first_call_s"] - r["second_call_s"], 0.0)
    return out


def _scaling(repeats: int) -> list[dict]:
    rows = []
    cases = [("NP", v, {"optimiser": {"NP": v}}) for v in (10, 25, 50)]
    cases += [("G_max", v, {"optimiser": {"G_max": v}}) for v in (25, 50, 100)]
    cases += [("dw", v, {"window": {"dw": v}}) for v in (0.025, 0.05, 0.1)]
    for name, value, extra in cases:
        given = {"plant": {"t_final": 1.0}, **extra}
        r = _timed_runs(_cfg("numba", **given), repeats)
        rows.append({"parameter": name, "value": value, **r})
    return rows


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--quick", action="store_true", help="numpy reference on t_f = 0.6 s, scaled up")
    ap.add_argument("--no-compile", action="store_true", help="skip the cold/warm JIT subprocesses")
    ap.add_argument("--no-scaling", action="store_true")
    ap.add_argument("--out", type=Path, default=BENCH_JSON)
    args = ap.parse_args(argv)

    load0 = list(os.getloadavg())  # the machine is shared: record how busy it was
    # warm-up: compile (or load from cache) before anything is timed
    dm.closed_loop(_cfg("numba", plant={"t_final": 0.1}), "mde", VARIANT, 0, 1)
    _run_baseline(_cfg("numba", plant={"t_final": 0.1}), "mde", VARIANT, 0, 1)

    base, old, fast, identical = _side_by_side(_cfg("numba"), args.repeats)
    simd_ratio = base["median_s"] / fast["median_s"]
    simd_cpu_ratio = base["cpu_median_s"] / fast["cpu_median_s"]
    sampler_ratio = old["median_s"] / fast["median_s"]
    sampler_cpu_ratio = old["cpu_median_s"] / fast["cpu_median_s"]
    if args.quick:
        short = _timed_runs(_cfg("numpy", plant={"t_final": 0.6}), 1)
        scale = fast["n_evaluations"] / short["n_evaluations"]
        ref = {**short, "median_s": short["median_s"] * scale, "min_s": short["min_s"] * scale,
               "max_s": short["max_s"] * scale, "cpu_median_s": short["cpu_median_s"] * scale,
               "note": f"t_f = 0.6 s run ({short['n_evaluations']} evaluations) scaled by x{scale:.2f} "
                       "(evaluation count of the full numba run)",
               "measured_s": short["median_s"]}
    else:
        ref = _timed_runs(_cfg("numpy"), 1)
        ref["note"] = "one full t_f = 3 s run"
    ratio = ref["median_s"] / fast["median_s"]
    cpu_ratio = ref["cpu_median_s"] / fast["cpu_median_s"]

    print(f"\nDC-motor closed loop, exp1 defaults, {VARIANT['name']} F={VARIANT['F']} K={VARIANT['K']}, "
          f"run {SEED} of base seed {BASE_SEED}")
    print(f"{'engine':<8}{'median s':>10}{'min s':>9}{'max s':>9}{'cpu s':>9}{'reps':>6}{'evals':>9}"
          f"{'evals/s':>12}{'us/eval':>9}")
    for name, r in (("simd", fast), ("argsort", old), ("baseline", base), ("numpy", ref)):
        print(f"{name:<8}{r['median_s']:>10.3f}{r['min_s']:>9.3f}{r['max_s']:>9.3f}{r['cpu_median_s']:>9.3f}"
              f"{r['repeats']:>6}{r['n_evaluations']:>9}{r['evals_per_s']:>12.0f}{r['us_per_eval']:>9.3f}")
    print(f"numpy: {ref['note']}")
    print(f"speed-up baseline/simd: x{simd_ratio:.2f} wall, x{simd_cpu_ratio:.2f} cpu; identical results: {identical}")
    print(f"speed-up argsort/simd (the index sampler before issue 26): x{sampler_ratio:.2f} wall, "
          f"x{sampler_cpu_ratio:.2f} cpu (target x1.6)")
    print(f"speed-up numpy/simd: x{ratio:.1f} wall, x{cpu_ratio:.1f} cpu")
    # one core: the kernel is single-threaded, so its CPU time is its one-core time; wall time
    # is also shown because it is what a user waits for, but other processes inflate it
    print(f"target simd median <= {TARGET_S} s on one core: cpu {fast['cpu_median_s']:.3f} s "
          f"{'met' if fast['cpu_median_s'] <= TARGET_S else 'NOT met'}; wall {fast['median_s']:.3f} s "
          f"{'met' if fast['median_s'] <= TARGET_S else 'NOT met'} (load average at start {load0[0]:.2f} "
          f"on {os.cpu_count()} cpus)")
    same = fast["mean_abs_error"] == ref["mean_abs_error"] if not args.quick else None
    if same is not None:
        print(f"same mean_abs_error in both engines: {same} ({fast['mean_abs_error']:.6f} vs "
              f"{ref['mean_abs_error']:.6f})")

    figures = {"config": {"variant": VARIANT, "seed": SEED, "base_seed": BASE_SEED, "t_final": 3.0,
                          "NP": 25, "G_max": 50, "dw": 0.05},
               "numba": fast, "argsort": old, "baseline": base, "numpy": ref, "speedup": ratio, "speedup_cpu": cpu_ratio,
               "speedup_vs_argsort": sampler_ratio, "speedup_vs_argsort_cpu": sampler_cpu_ratio,
               "speedup_vs_baseline": simd_ratio, "speedup_vs_baseline_cpu": simd_cpu_ratio,
               "identical_to_baseline": identical, "target_s": TARGET_S,
               "target_met_cpu": fast["cpu_median_s"] <= TARGET_S, "target_met_wall": fast["median_s"] <= TARGET_S}
    if not args.no_compile:
        comp = _compile_times()
        print("\nJIT (fresh interpreter, t_f = 0.1 s probe run)")
        print(f"{'cache':<8}{'import s':>10}{'1st call s':>12}{'2nd call s':>12}{'jit s':>9}")
        for label, r in comp.items():
            print(f"{label:<8}{r['import_s']:>10.2f}{r['first_call_s']:>12.2f}{r['second_call_s']:>12.3f}"
                  f"{r['jit_s']:>9.2f}")
        figures["compile"] = comp
    if not args.no_scaling:
        reps = max(3, args.repeats // 2)
        sc = _scaling(reps)
        print(f"\nScaling of the numba engine (t_f = 1.0 s, median of {reps})")
        print(f"{'param':<7}{'value':>7}{'median s':>10}{'cpu s':>8}{'windows':>9}{'evals':>9}{'us/eval':>9}"
              f"{'diverged':>10}")
        for r in sc:
            print(f"{r['parameter']:<7}{r['value']:>7g}{r['median_s']:>10.3f}{r['cpu_median_s']:>8.3f}{r['n_windows']:>9}"
                  f"{r['n_evaluations']:>9}{r['us_per_eval']:>9.3f}{str(r['diverged']):>10}")
        figures["scaling"] = sc
    figures["machine"] = {"cpus": os.cpu_count(), "loadavg_at_start": load0, "loadavg_at_end": list(os.getloadavg())}
    merge_json(args.out, "dc_motor", figures)
    print(f"\nwrote {args.out} [dc_motor]")
    return figures


if __name__ == "__main__":
    main()
