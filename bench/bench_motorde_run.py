"""Benchmark: ``motorde run`` end to end, its cost per run beside the run's own time, and a
process's fixed cost.

Usage: ``python bench/bench_motorde_run.py [--repeats 3] [--small 5] [--large 25]``

Each repeat runs, in fresh processes and interleaved (so that all see the same load):

* ``motorde run configs/exp1.yaml --variant current-to-rand/1 --jobs 1 --seeds S`` into a new
  folder, for S = ``--small`` and ``--large``: the process's wall and CPU time;
* the same command again on the finished ``--small`` folder (every run cached): the start-up, the
  planning and the final runs.csv rebuild, without any kernel.

From them: the **cost per run** is the slope (T_large - T_small) / (large - small), set against
the mean ``wall_seconds`` of the runs (a run's own time: the engine's set-up, the compiled closed
loop and its summary, ``dc_result``), so the ratio is what a run costs in ``motorde run`` over
what it computes; the **fixed cost** of a process is T_small - small x slope (start-up, numba's
start and the kernel load from numba's cache, the final rebuild); the **start-up** alone is the
finished command's time. The medians over the repeats go to ``results/bench.json`` under
``"motorde_run"``.
"""
from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))  # _common, when run as a script
from _common import BENCH_JSON, ROOT, machine, merge_json  # noqa: E402

CONFIG = "configs/exp1.yaml"
VARIANT = "current-to-rand/1"


def _motorde() -> list[str]:
    """The ``motorde`` entry point of this interpreter's environment (as a user calls it)."""
    return [str(Path(sys.executable).with_name("motorde"))]


def timed(seeds: int, out: Path) -> tuple[float, float]:
    """(wall s, CPU s of the child) of one ``motorde run`` process."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run(_motorde() + ["run", CONFIG, "--variant", VARIANT, "--jobs", "1", "--seeds", str(seeds),
                                 "--out", str(out), "--quiet"],
                   cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def run_seconds(out: Path) -> np.ndarray:
    """The ``wall_seconds`` of every run in ``out`` (a run's own time)."""
    import pandas as pd

    return pd.read_csv(out / "exp1" / "runs.csv")["wall_seconds"].to_numpy(float)


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--small", type=int, default=5)
    ap.add_argument("--large", type=int, default=25)
    a = ap.parse_args(argv)
    if a.large <= a.small:
        ap.error(f"--large {a.large}: must exceed --small ({a.small})")
    load_start = list(os.getloadavg())
    rows = []
    with tempfile.TemporaryDirectory(prefix="motorde-bench-run-") as tmp:
        for r in range(a.repeats):
            small, large = Path(tmp) / f"s{r}", Path(tmp) / f"l{r}"
            ws, cs = timed(a.small, small)
            wl, cl = timed(a.large, large)
            wf, cf = timed(a.small, small)  # every run finished: start-up, planning, rebuild
            own = float(np.mean(run_seconds(large)))
            slope = (wl - ws) / (a.large - a.small)
            rows.append({"small_s": ws, "large_s": wl, "finished_s": wf, "small_cpu_s": cs, "large_cpu_s": cl,
                         "finished_cpu_s": cf, "per_run_s": slope, "run_own_s": own,
                         "per_run_cpu_s": (cl - cs) / (a.large - a.small),
                         "fixed_s": ws - a.small * slope})
            print(f"repeat {r}: {a.small} seeds {ws:.2f} s, {a.large} seeds {wl:.2f} s, finished {wf:.2f} s; "
                  f"per run {slope:.3f} s against its own {own:.3f} s (x{slope / own:.3f})", flush=True)
    med = {k: float(np.median([row[k] for row in rows])) for k in rows[0]}
    ratio = float(np.median([row["per_run_s"] / row["run_own_s"] for row in rows]))
    print(f"\nmedian of {a.repeats}: per run {med['per_run_s']:.3f} s (cpu {med['per_run_cpu_s']:.3f}) against a "
          f"run's own {med['run_own_s']:.3f} s: x{ratio:.3f}")
    print(f"fixed cost of a process {med['fixed_s']:.2f} s; start-up with every run finished "
          f"{med['finished_s']:.2f} s (cpu {med['finished_cpu_s']:.2f})")
    figures = {"config": CONFIG, "variant": VARIANT, "small": a.small, "large": a.large, "repeats": rows,
               "median": med, "per_run_over_own": ratio,
               "machine": {**machine(), "loadavg_at_start": load_start, "loadavg_at_end": list(os.getloadavg())}}
    merge_json(BENCH_JSON, "motorde_run", figures)
    return figures


if __name__ == "__main__":
    main()
