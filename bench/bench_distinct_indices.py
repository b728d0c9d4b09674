"""Benchmark: the distinct indices of one MDE generation, sampler by sampler, kernel by kernel.

Usage: ``python bench/bench_distinct_indices.py [--repeats 7] [--calls 20000] [--np 25 50 200] [--k 3]``

Measured in the same process, alternating, each kernel called ``--calls`` times from a compiled
loop (so no Python call overhead is in the figure), ``--repeats`` times:

* ``sequential``: ``distinct_indices_sequential`` on the inline PCG64 state, k bounded integer
  draws per member (``optimiser.index_sampler: sequential``, the default);
* ``seq-generator``: the same sampler calling the Generator per draw (the baseline engine's);
* ``lanes``: ``distinct_indices_lanes``, the argsort sampler's NP x NP block with its rows drawn in
  lockstep (``index_sampler: argsort``, what the engine ran before issue 26);
* ``serial``: ``distinct_indices_pcg``, the argsort block one draw after the other on the inline
  PCG64 state (the engine's kernel before the lanes);
* ``generator``: ``distinct_indices`` calling the Generator per draw (the argsort baseline's).

The kernels of each sampler give the same indices from the same stream, which is checked first.
Figures (us per call) are merged into ``results/bench.json`` under the key ``"distinct_indices"``.
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from numba import njit

sys.path.insert(0, str(Path(__file__).resolve().parent))  # _common, when run as a script
from _common import BENCH_JSON, machine, merge_json  # noqa: E402

from motorde.kernels import dc_kernels as K  # noqa: E402


def _looped(kernel):
    @njit(cache=False)
    def loop(g, n_pop, k, R, calls):
        for _ in range(calls):
            kernel(g, n_pop, k, R)
    return loop


KERNELS = {"sequential": _looped(K.distinct_indices_sequential), "seq-generator": _looped(K.distinct_indices_sequential),
           "lanes": _looped(K.distinct_indices_lanes), "serial": _looped(K.distinct_indices_pcg),
           "generator": _looped(K.distinct_indices)}
ON_GENERATOR = ("seq-generator", "generator")
# each sampler's kernels, the reference (on the Generator) last
SAMPLERS = {"sequential": ("sequential", "seq-generator"), "argsort": ("lanes", "serial", "generator")}


def _stream(name: str, seed: int):
    g = np.random.default_rng(seed)
    return g if name in ON_GENERATOR else K.pcg_state(g)


def _same_indices(n_pop: int, k: int) -> bool:
    ok = True
    for names in SAMPLERS.values():
        out = {}
        for name in names:
            g, R = _stream(name, 7), np.zeros((n_pop, 4), np.int64)
            KERNELS[name](g, n_pop, k, R, 3)
            if name not in ON_GENERATOR:  # the state left behind, as a Generator to compare with
                st, g = g, np.random.default_rng(0)
                K.set_pcg_state(g, st)
            out[name] = (R[:, :k].copy(), g.bit_generator.state)
        ref = out[names[-1]]
        ok = ok and all(np.array_equal(r, ref[0]) and state == ref[1] for r, state in out.values())
    return ok


def measure(n_pop: int, k: int, calls: int, repeats: int) -> dict:
    us = {name: [] for name in KERNELS}
    R = np.zeros((n_pop, 4), np.int64)
    for _ in range(repeats):
        for name, loop in KERNELS.items():
            g = _stream(name, 1)
            t0 = time.perf_counter()
            loop(g, n_pop, k, R, calls)
            us[name].append(1e6 * (time.perf_counter() - t0) / calls)
    fig = {name: {"us_per_call_median": float(np.median(t)), "us_per_call_min": float(np.min(t))}
           for name, t in us.items()}
    fig["lanes_over_sequential"] = fig["lanes"]["us_per_call_median"] / fig["sequential"]["us_per_call_median"]
    fig["serial_over_lanes"] = fig["serial"]["us_per_call_median"] / fig["lanes"]["us_per_call_median"]
    fig["generator_over_lanes"] = fig["generator"]["us_per_call_median"] / fig["lanes"]["us_per_call_median"]
    return fig


def main(argv: list[str] | None = None) -> dict:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--calls", type=int, default=20000)
    ap.add_argument("--np", type=int, nargs="+", default=[25, 50, 200])
    ap.add_argument("--k", type=int, default=3)
    a = ap.parse_args(argv)
    load0 = machine()
    rows = []
    print(f"distinct indices, k = {a.k}: us per call, median (min) of {a.repeats} x {a.calls} calls")
    print(f"{'NP':>5} " + " ".join(f"{n:>17}" for n in KERNELS) + f" {'lanes/seq':>10} {'same':>5}")
    for n_pop in a.np:
        same = _same_indices(n_pop, a.k)
        calls = max(1, a.calls * 625 // (n_pop * n_pop))  # about the same time per NP
        f = measure(n_pop, a.k, calls, a.repeats)
        rows.append({"NP": n_pop, "k": a.k, "calls": calls, "identical": same, **f})
        cells = " ".join(f"{f[n]['us_per_call_median']:>7.3f} ({f[n]['us_per_call_min']:>7.3f})" for n in KERNELS)
        print(f"{n_pop:>5} {cells} {f['lanes_over_sequential']:>9.2f}x {str(same):>5}")
    figures = {"rows": rows, "machine_start": load0, "machine_end": machine()}
    print(f"load average {load0['loadavg']} -> {figures['machine_end']['loadavg']} on {load0['cpus']} cpus")
    merge_json(BENCH_JSON, "distinct_indices", figures)
    print(f"wrote {BENCH_JSON} [distinct_indices]")
    return figures


if __name__ == "__main__":
    main()
