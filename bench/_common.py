"""Helpers shared by the ``bench_*.py`` scripts (not itself a benchmark: ``make bench`` runs
``bench/bench_*.py`` only)."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
BENCH_JSON = ROOT / "results" / "bench.json"


def summary(times: list[float]) -> dict:
    """median / min / max (s) and the repeat count of a list of timings."""
    t = np.asarray(times, float)
    return {"median_s": float(np.median(t)), "min_s": float(t.min()), "max_s": float(t.max()),
            "repeats": int(t.size)}


def machine() -> dict:
    """CPU count and load average: the machine is shared, so every figure records how busy it was."""
    return {"cpus": os.cpu_count(), "loadavg": list(os.getloadavg())}


def merge_json(path: Path, key: str, figures: dict) -> None:
    """Read ``path``, replace ``key``, write back atomically (other benchmarks keep their keys).

    Creates the parent directory, so a fresh clone without ``results/`` works.
    """
    data = {}
    if path.exists():
        try:
            data = json.loads(path.read_text())
        except json.JSONDecodeError:
            data = {}
    data[key] = figures
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".json.tmp{os.getpid()}")  # per-process name: two benches never share it
    tmp.write_text(json.dumps(data, indent=2, sort_keys=True) + "\n")
    tmp.replace(path)  # atomic, so a concurrent reader never sees half a file


def probe_in_fresh_interpreters(probe: str) -> dict:
    """Run the Python source ``probe`` in two fresh interpreters sharing a new numba cache dir:
    first with it empty (``cold``: compiles), then filled (``warm``: loads). ``probe`` prints
    one JSON object as its last line; -> {"cold": obj, "warm": obj}."""
    out = {}
    with tempfile.TemporaryDirectory(prefix="motorde-numba-cache-") as cache:
        env = dict(os.environ, NUMBA_CACHE_DIR=cache)
        for label in ("cold", "warm"):
            p = subprocess.run([sys.executable, "-c", probe], env=env, cwd=ROOT, capture_output=True,
                               text=True, check=True)
            out[label] = json.loads(p.stdout.strip().splitlines()[-1])
    return out
