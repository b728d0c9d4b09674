"""Benchmark: the distinct indices of one MDE generation, sampler by sampler, kernel by kernel.

Usage: ``python bench/bench_distinct_indices.py [--repeats 7] [--calls 20000] [--np 25 50 200] [--k 3]``

Measured in the same process, alternating, each kernel called ``--calls`` times from a compiled
loop (so no Python call overhead is in the figure), ``--repeats`` times:

* ``sequential``: ``distinct_indices_sequential`` on the inline PCG64 state, k bounded integer
  draws per member (``optimiser.index_sampler: sequential``, the default);
* ``lanes``: ``distinct_indices_lanes``, the argsort sampler's NP x NP block with its rows drawn in
  lockstep (``index_sampler: argsort``, what the engine ran before issue 26);
* ``rows``: ``distinct_indices``, the same block row by row, one draw after the other (argsort
  beyond NP = 2048, and the loop the lanes are tested against).

Every kernel gives the indices of its sampler's numpy reference from the same stream, and leaves
the same state, which is checked first.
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

from motorde.kernels import dc as K  # noqa: E402
from motorde.optimisers import de_variants as dv  # noqa: E402


def _looped(kernel):
    @njit(cache=False)
    def loop(g, n_pop, k, R, calls):
        for _ in range(calls):
            kernel(g, n_pop, k, R)
    return loop


KERNELS = {"sequential": _looped(K.distinct_indices_sequential), "lanes": _looped(K.distinct_indices_lanes),
           "rows": _looped(K.distinct_indices)}
# each kernel's numpy reference (de_variants), on a Generator
REFERENCES = {"sequential": dv.distinct_indices_sequential, "lanes": dv.distinct_indices_argsort,
              "rows": dv.distinct_indices_argsort}


def _stream(seed: int):
    return K.pcg_state(np.random.default_rng(seed))


def _same_indices(n_pop: int, k: int) -> bool:
    ok = True
    for name, loop in KERNELS.items():
        st, R = _stream(7), np.zeros((n_pop, 4), np.int64)
        g_ref = np.random.default_rng(7)
        for _ in range(3):  # three calls, each checked against the reference's
            loop(st, n_pop, k, R, 1)
            ok = ok and np.array_equal(R[:, :k], REFERENCES[name](n_pop, k, g_ref))
        g = np.random.default_rng(0)
        K.set_pcg_state(g, st)  # the state left behind, as a Generator to compare with
        ok = ok and g.bit_generator.state == g_ref.bit_generator.state
    return ok


def measure(n_pop: int, k: int, calls: int, repeats: int) -> dict:
    us = {name: [] for name in KERNELS}
    R = np.zeros((n_pop, 4), np.int64)
    for _ in range(repeats):
        for name, loop in KERNELS.items():
            g = _stream(1)
            t0 = time.perf_counter()
            loop(g, n_pop, k, R, calls)
            us[name].append(1e6 * (time.perf_counter() - t0) / calls)
    fig = {name: {"us_per_call_median": float(np.median(t)), "us_per_call_min": float(np.min(t))}
           for name, t in us.items()}
    fig["lanes_over_sequential"] = fig["lanes"]["us_per_call_median"] / fig["sequential"]["us_per_call_median"]
    fig["rows_over_lanes"] = fig["rows"]["us_per_call_median"] / fig["lanes"]["us_per_call_median"]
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
