"""Benchmark: the CVT concurrent-design problem (IJNME 2007).

Usage: ``python bench/bench_cvt.py [--repeats 5] [--mde-repeats 1] [--ga-repeats 1]
[--no-compile] [--no-ga] [--out results/bench.json]``

Figures (median / min / max over repeats, in one process, after a warm-up that loads the JIT).
The population and the MDE figures are measured for both integrators of ``plants.cvt``, in the
same process one after the other, and their ratio is printed: "population" (the lockstep SIMD
kernel that runs by default) and "sequential" (the one-design-at-a-time kernel it replaced, kept
as reference and baseline; ``--no-baseline`` skips it):

* model evaluations per second: ``plants.cvt.simulate`` on a population of NP = 200 designs
  uniform in the configs/cvt_mde.yaml box;
* time per CVT MDE run: configs/cvt_mde.yaml (NP = 200, G_max = 100, 20,200 evaluations), seed 0,
  exactly what ``motorde run`` executes per seed (the baseline through ``CVTParams.kernel``);
  1 repeat by default (``--mde-repeats``), and the two runs' results must be identical;
* the goal-attainment protocol's total time: every run of configs/cvt_goal_attainment.yaml
  (Table II, single objective, warm starts, random starts) back to back, one core; 1 repeat by
  default (``--ga-repeats``);
* objective error against the tight stiff reference: ``plants.cvt.reference`` (solve_ivp Radau,
  rtol 1e-9, atol 1e-12, restarted at every theta_R wrap), as tests/plants/test_cvt.py does, on
  three Table IV designs; max |ours / ref - 1| over designs and both objectives (deterministic,
  so computed once; its solve time is not a benchmark);
* JIT compile time of the CVT kernel (float64 and the complex128 complex-step version), each in
  a fresh subprocess: "cold" with an empty ``NUMBA_CACHE_DIR``, "warm" with it filled.

Figures are merged into ``results/bench.json`` under ``"cvt"`` (read, update that key, write back).
"""
from __future__ import annotations

import argparse
import contextlib
import sys
import time
from pathlib import Path

import numpy as np
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))  # _common, when run as a script
from _common import BENCH_JSON, ROOT, machine, merge_json, probe_in_fresh_interpreters, summary  # noqa: E402

from motorde.families.cvt import family as cvt_family  # noqa: E402
from motorde.runner.config import resolve_config  # noqa: E402
from motorde.plants.cvt import reference, sensitivities, simulate  # noqa: E402

NP_EVAL = 200
TARGET_MDE_S = 10.0  # issue 15 (issue 6 asked for 60 s)
TARGET_GA_S = 120.0
TARGET_ERR = 1e-3
# Table IV rows checked against the reference: row 12 is tests/plants/test_cvt.py's design
REF_ROWS = (12, 1, 28)

_COMPILE_PROBE = r"""
import json, time
import numpy as np
t0 = time.perf_counter()
from motorde.plants.cvt import CVTParams, sensitivities, simulate
t_import = time.perf_counter() - t0
P = CVTParams(dt=2e-3, t_final=0.02)  # 10 steps: the call time is the compile / cache load
x = np.array([[28.843277, 0.001764, 0.020282, 0.055027, 5.024443, 0.017157]])
out = {"import_s": t_import}
for name, f in (("float64", simulate), ("complex128", sensitivities)):
    t1 = time.perf_counter(); f(x, P); first = time.perf_counter() - t1
    t2 = time.perf_counter(); f(x, P); second = time.perf_counter() - t2
    out[name] = {"first_call_s": first, "second_call_s": second, "jit_s": max(first - second, 0.0)}
print(json.dumps(out))
"""


def load_cfg(name: str) -> dict:
    """The resolved configs/<name>.yaml."""
    return resolve_config(yaml.safe_load((ROOT / "configs" / f"{name}.yaml").read_text()))


@contextlib.contextmanager
def cvt_kernel(kernel: str):
    """Every CVTParams that ``cvt_family`` builds uses ``kernel`` (benchmark-only switch)."""
    orig = cvt_family.params_from_cfg
    cvt_family.params_from_cfg = lambda cfg: orig(cfg).with_(kernel=kernel)
    try:
        yield
    finally:
        cvt_family.params_from_cfg = orig


def eval_rate(cfg: dict, repeats: int, kernel: str = "auto") -> dict:
    """simulate() on NP_EVAL designs uniform in the box: evaluations per second."""
    problem = cvt_family.make_problem(cfg)
    X = problem.lower + np.random.default_rng(0).random((NP_EVAL, 6)) * (problem.upper - problem.lower)
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        simulate(X, problem.params, kernel=kernel)
        times.append(time.perf_counter() - t0)
    s = summary(times)
    s.update(population=NP_EVAL, evals_per_s=NP_EVAL / s["median_s"],
             us_per_eval=1e6 * s["median_s"] / NP_EVAL, n_steps=int(round(problem.params.t_final / problem.params.dt)))
    return s


def mde_runs(cfg: dict, repeats: int) -> dict:
    """``cvt_family.execute`` of the mde algorithm, seed 0, ``repeats`` times."""
    alg = next(a for a in cfg["algorithms"] if a["name"] == "mde")
    times, row = [], {}
    for _ in range(repeats):
        t0 = time.perf_counter()
        row, _ = cvt_family.execute(cfg, alg, alg["variants"][0], 0)
        times.append(time.perf_counter() - t0)
    s = summary(times)
    s.update(n_evaluations=int(row["n_evaluations"]), evals_per_s=row["n_evaluations"] / s["median_s"],
             n_nondominated=int(row["n_nondominated"]), hypervolume=float(row["hypervolume"]),
             phi1_min=float(row["phi1_min"]), phi2_min=float(row["phi2_min"]),
             NP=cfg["optimiser"]["NP"], G_max=cfg["optimiser"]["G_max"])
    return s


def ga_protocol(cfg: dict, repeats: int) -> dict:
    """Every goal-attainment run of the config, back to back: total time per repeat."""
    alg = next(a for a in cfg["algorithms"] if a["name"] == "goal_attainment")
    times, n_conv, n_sim = [], 0, 0
    for _ in range(repeats):
        n_conv = n_sim = 0
        t0 = time.perf_counter()
        for variant in alg["variants"]:
            row, _ = cvt_family.execute(cfg, alg, variant, 0)
            n_conv += bool(row["converged"])
            n_sim += int(row["n_simulations"])
        times.append(time.perf_counter() - t0)
    s = summary(times)
    s.update(n_runs=len(alg["variants"]), n_converged=n_conv, n_simulations=n_sim,
             protocols=alg["params"]["protocols"])
    return s


def reference_error(cfg: dict) -> dict:
    """max |Phi / Phi_ref - 1| of the integrator against the tight Radau solve (tests/plants/test_cvt.py)."""
    params = cvt_family.params_from_cfg(cfg)
    rows = cvt_family.published()["table_IV"]
    per = []
    t0 = time.perf_counter()
    for r in REF_ROWS:
        p = np.asarray(rows[r - 1]["p"], float)
        ref = reference(p, params, method="Radau", rtol=1e-9, atol=1e-12)
        ours = simulate(p[None, :], params)[0]
        per.append({"table_IV_row": r, "phi": ours.tolist(), "phi_ref": ref.tolist(),
                    "rel_err": np.abs(ours / ref - 1).tolist()})
    worst = max(max(e["rel_err"]) for e in per)
    return {"designs": per, "max_rel_err": float(worst), "tolerance": "Radau rtol 1e-9 atol 1e-12",
            "reference_solve_s": time.perf_counter() - t0, "dt": params.dt}


def compile_times() -> dict:
    """First-call times in fresh interpreters: empty cache dir (cold), then the filled one (warm)."""
    return probe_in_fresh_interpreters(_COMPILE_PROBE)


def _row(label: str, s: dict, extra: str = "") -> str:
    return f"{label:<34}{s['median_s']:>10.3f}{s['min_s']:>9.3f}{s['max_s']:>9.3f}{s['repeats']:>6}  {extra}"


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5, help="repeats of the population evaluation")
    ap.add_argument("--mde-repeats", type=int, default=1)
    ap.add_argument("--ga-repeats", type=int, default=1)
    ap.add_argument("--no-compile", action="store_true", help="skip the cold/warm JIT subprocesses")
    ap.add_argument("--no-ga", action="store_true", help="skip the goal-attainment protocol")
    ap.add_argument("--no-baseline", action="store_true", help="skip the sequential-kernel baseline")
    ap.add_argument("--out", type=Path, default=BENCH_JSON)
    args = ap.parse_args(argv)

    load0 = machine()
    mde_cfg = load_cfg("cvt_mde")
    ga_cfg = load_cfg("cvt_goal_attainment")
    # warm-up: both kernel signatures compiled or loaded from numba's cache before any timing
    x = np.asarray(cvt_family.published()["table_IV"][0]["p"], float)[None, :]
    simulate(x, cvt_family.params_from_cfg(mde_cfg))
    sensitivities(x, cvt_family.params_from_cfg(mde_cfg))

    simulate(np.repeat(x, 8, axis=0), cvt_family.params_from_cfg(mde_cfg))  # the population kernel

    figures: dict = {}
    figures["evaluation"] = ev = eval_rate(mde_cfg, args.repeats)
    figures["mde_run"] = mde = mde_runs(mde_cfg, args.mde_repeats)
    if not args.no_baseline:
        figures["evaluation_baseline"] = ev0 = eval_rate(mde_cfg, args.repeats, kernel="sequential")
        with cvt_kernel("sequential"):
            figures["mde_run_baseline"] = mde0 = mde_runs(mde_cfg, args.mde_repeats)
        same = all(mde0[k] == mde[k] for k in ("n_nondominated", "hypervolume", "phi1_min", "phi2_min"))
        figures["ratio"] = {"evaluation": ev0["median_s"] / ev["median_s"],
                            "mde_run": mde0["median_s"] / mde["median_s"], "mde_results_identical": same}
    if not args.no_ga:
        figures["goal_attainment"] = ga_protocol(ga_cfg, args.ga_repeats)
    figures["reference_error"] = err = reference_error(mde_cfg)

    print(f"\nCVT (configs/cvt_mde.yaml model, dt = {err['dt']:g} s, {ev['n_steps']} steps per simulation)")
    print(f"{'figure':<34}{'median s':>10}{'min s':>9}{'max s':>9}{'reps':>6}")
    print(_row(f"simulate, population of {NP_EVAL}", ev,
               f"{ev['evals_per_s']:.0f} evals/s, {ev['us_per_eval']:.0f} us/eval"))
    print(_row(f"MDE run (NP {mde['NP']}, G_max {mde['G_max']})", mde,
               f"{mde['n_evaluations']} evals, {mde['evals_per_s']:.0f} evals/s; target <= {TARGET_MDE_S:g} s "
               f"{'met' if mde['median_s'] <= TARGET_MDE_S else 'NOT met'}"))
    if "ratio" in figures:
        r = figures["ratio"]
        print(_row("  baseline: simulate, sequential", ev0, f"population kernel x{r['evaluation']:.2f} faster"))
        print(_row("  baseline: MDE run, sequential", mde0,
                   f"population kernel x{r['mde_run']:.2f} faster; same MDE result: {r['mde_results_identical']}"))
    if "goal_attainment" in figures:
        ga = figures["goal_attainment"]
        print(_row(f"goal-attainment protocol ({ga['n_runs']} runs)", ga,
                   f"{ga['n_converged']} converged, {ga['n_simulations']} simulations; target <= "
                   f"{TARGET_GA_S:g} s {'met' if ga['median_s'] <= TARGET_GA_S else 'NOT met'}"))
    print(f"objective error vs Radau (rows {', '.join(map(str, REF_ROWS))} of Table IV): max "
          f"{100 * err['max_rel_err']:.4f} % (target <= {100 * TARGET_ERR:g} %: "
          f"{'met' if err['max_rel_err'] <= TARGET_ERR else 'NOT met'})")
    if not args.no_compile:
        figures["compile"] = comp = compile_times()
        print("\nCVT kernel JIT (fresh interpreter, 10-step probe)")
        print(f"{'cache':<8}{'import s':>10}{'float64 jit s':>15}{'complex jit s':>15}")
        for label, r in comp.items():
            print(f"{label:<8}{r['import_s']:>10.2f}{r['float64']['jit_s']:>15.2f}{r['complex128']['jit_s']:>15.2f}")
    figures["targets"] = {"mde_run_s": TARGET_MDE_S, "goal_attainment_s": TARGET_GA_S, "rel_err": TARGET_ERR}
    figures["machine"] = {"at_start": load0, "at_end": machine()}
    merge_json(args.out, "cvt", figures)
    print(f"\nwrote {args.out} [cvt]")
    return figures


if __name__ == "__main__":
    main()
