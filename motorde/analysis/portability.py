"""The same numbers on another machine: how far two results folders, or two reports, are apart,
and how to compute on this machine as a CPU of a lower instruction-set level would
(docs/reproduction.md, "Same numbers on another machine").

* :func:`compare_runs`: the runs two folders share (by run key), per experiment, algorithm and
  column: how many rows differ and by how much (relative to the larger magnitude).
* :data:`BOUNDS` and :func:`outside_bounds`: the documented bound of each experiment between two
  instruction-set levels, and the comparisons that exceed it.
* :func:`emulation`: the environment under which this machine computes as the level below its
  own does: numpy's CPU dispatch (``NPY_DISABLE_CPU_FEATURES``) and the C library's function
  variants (``GLIBC_TUNABLES``). OpenBLAS stays on the kernels motorde pins on every machine
  (``core.machine``); numba's target CPU (``NUMBA_CPU_NAME``) changes no float (measured, and
  checked by ``make portability``) but would recompile every kernel, so the quick check leaves it.
* :func:`run_subset`: the fixed set of short runs the cross-machine test compares.
* :func:`compare_reports`: two report folders file by file. A text file (Markdown, HTML, csv,
  tex) is split into numbers and the text between them: the text must be equal, each number
  equal within ``rtol``; any other file byte for byte.
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd

# run-row columns that say how or where a run was made, not what it computed
NOT_RESULTS = {"wall_seconds", "git_commit", "motorde_version", "platform", "cpu_isa", "blas_core",
               "numpy_version", "scipy_version", "numba_version", "run_key", "config_hash"}
TEXT_SUFFIXES = {".md", ".html", ".csv", ".tex", ".txt", ".json", ".yaml"}
_NUMBER = re.compile(r"[-+]?(?:\d+\.\d*|\.\d+|\d+)(?:[eE][-+]?\d+)?")

# The largest relative difference of any result column between the runs of one machine and those
# of another, per ``experiment`` or ``experiment:algorithm`` (counts such as iterations are
# columns too); absent: 0, bit-identical. Measured with ``make portability`` (docs/reproduction.md):
#
# * x86-64-v4 (AVX-512) and x86-64-v3 (AVX2 + FMA): every result is computed by the same
#   instructions on both (numpy's dispatched loops are avoided, OpenBLAS is pinned, glibc takes
#   the same FMA variants), so nothing may differ.
# * x86-64-v3 and x86-64-v2 (no AVX2, no FMA): glibc's pow, exp, sin ... without FMA differ from
#   the FMA variants in the last bit for ~0.1 % of arguments. NSGA-II's SBX and mutation (pow) then
#   steer Exp 4 and the NSGA-II benchmark runs into other populations, so a run's values are not
#   bounded (the claims are: the cross-machine test compares them); the CVT's SQP converges to the
#   same design within its tolerance, in other iteration counts.
BOUNDS: dict[tuple[str, str], dict[str, float]] = {
    ("x86-64-v4", "x86-64-v3"): {},
    ("x86-64-v3", "x86-64-v2"): {
        "exp4:nsga2": math.inf,
        "benchmarks:nsga2": math.inf,
        "benchmarks": 1e-12,                       # objectives through libm's sin, cos, atan2
        "cvt_goal_attainment": 1e-5,              # designs and Phi: SLSQP's ftol 1e-8 and tol_feas 1e-6
        "cvt_goal_attainment/iterations": math.inf,
        "cvt_goal_attainment/n_simulations": math.inf,
        "cvt_goal_attainment/max_violation": math.inf,  # ~1e-9 values near 0: relative is meaningless
        "cvt_goal_attainment/weights": math.inf,  # the text of an iterate-dependent vector
    },
}

# numpy >= 2.4 groups its x86 dispatch targets by level; older numpy names each feature
_NPY_ABOVE = {
    "x86-64-v3": "X86_V4 AVX512_ICL AVX512_SPR AVX512F AVX512CD AVX512_SKX AVX512_CLX AVX512_CNL AVX512_ICL",
    "x86-64-v2": "X86_V3 X86_V4 AVX512_ICL AVX512_SPR AVX AVX2 FMA3 F16C AVX512F AVX512CD AVX512_SKX",
}
_GLIBC_ABOVE = {
    "x86-64-v3": "glibc.cpu.hwcaps=-AVX512F,-AVX512DQ,-AVX512VL,-AVX512BW,-AVX512CD",
    "x86-64-v2": "glibc.cpu.hwcaps=-AVX2,-FMA,-AVX,-FMA4,-AVX512F,-AVX512DQ,-AVX512VL,-AVX512BW,-AVX512CD",
}
_LOWER = {"x86-64-v4": "x86-64-v3", "x86-64-v3": "x86-64-v2"}


def emulation(native: str, target: str | None = None) -> tuple[str, dict[str, str]] | None:
    """(``target``, the environment under which this machine computes as ``target`` does), or None
    when motorde documents no such level below ``native`` (x86-64-v2 and older, other
    architectures). ``target`` defaults to the level just below ``native``; any lower x86-64
    level may be named (an AVX-512 machine can compute as an x86-64-v2 one)."""
    below = _levels_below(native)
    if not below:
        return None
    target = below[0] if target is None else target
    if target not in below:
        raise ValueError(f"emulation target {target!r}: allowed below {native}: {', '.join(below)}")
    return target, {"NPY_DISABLE_CPU_FEATURES": _npy_disable(target), "GLIBC_TUNABLES": _GLIBC_ABOVE[target]}


def current_level(native: str | None = None) -> str:
    """The level this process computes as: this machine's (``native``, by default read off the
    CPU), or the lower level whose :func:`emulation` environment it runs under (``make
    test-emulated``), so that an emulation inside it goes one level further down."""
    import os

    from motorde.core.machine import cpu_isa

    native = native or cpu_isa()
    for target in _levels_below(native):
        if (os.environ.get("GLIBC_TUNABLES") == _GLIBC_ABOVE[target]
                and os.environ.get("NPY_DISABLE_CPU_FEATURES") == _npy_disable(target)):
            return target
    return native


def _levels_below(native: str) -> list[str]:
    out, level = [], _LOWER.get(native)
    while level is not None:
        out.append(level)
        level = _LOWER.get(level)
    return [lv for lv in out if lv in _GLIBC_ABOVE]


def bounds(native: str, target: str) -> dict[str, float]:
    """The documented bounds between ``native`` and a lower ``target``: the bounds of each step
    between them, the largest of each key (an unbounded step is unbounded over the whole way)."""
    steps, level = [], native
    while level != target:
        lower = _LOWER.get(level)
        if lower is None:
            raise ValueError(f"no documented path from {native} down to {target}")
        steps.append(BOUNDS[(level, lower)])
        level = lower
    out: dict[str, float] = {}
    for step in steps:
        for key, bound in step.items():
            out[key] = max(out.get(key, 0.0), bound)
    return out


def _npy_disable(target: str) -> str:
    """The names in ``_NPY_ABOVE[target]`` that this numpy knows (it refuses unknown ones)."""
    try:
        from numpy._core._multiarray_umath import __cpu_features__
    except ImportError:  # numpy < 2
        from numpy.core._multiarray_umath import __cpu_features__

    return " ".join(f for f in _NPY_ABOVE[target].split() if f in __cpu_features__)


def _rel(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    scale = np.maximum(np.abs(a), np.abs(b))
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(scale > 0, np.abs(a - b) / np.where(scale > 0, scale, 1.0), 0.0)


def compare_runs(a: Path, b: Path) -> pd.DataFrame:
    """One row per (experiment, algorithm, column) of the runs both folders hold: rows compared,
    rows that differ, and the largest relative and absolute difference (NaN equals NaN; a text
    column counts differing rows only, with NaN differences). Experiments in one folder only are
    left out."""
    out = []
    for csv in sorted(Path(a).glob("*/runs.csv")):
        other = Path(b) / csv.parent.name / "runs.csv"
        if not other.is_file():
            continue
        A = pd.read_csv(csv).drop_duplicates("run_key", keep="last").set_index("run_key")
        B = pd.read_csv(other).drop_duplicates("run_key", keep="last").set_index("run_key")
        keys = A.index.intersection(B.index)
        A, B = A.loc[keys], B.loc[keys]
        for alg in sorted(A["algorithm"].astype(str).unique()):
            rows = (A["algorithm"].astype(str) == alg).to_numpy()
            for col in [c for c in A.columns if c in B.columns and c not in NOT_RESULTS]:
                x, y = A.loc[rows, col], B.loc[rows, col]
                both_nan = (x.isna() & y.isna()).to_numpy()
                if pd.api.types.is_numeric_dtype(x) and pd.api.types.is_numeric_dtype(y):
                    xv, yv = x.to_numpy(float), y.to_numpy(float)
                    differ = ~((xv == yv) | both_nan)
                    max_rel = float(np.nanmax(_rel(xv, yv)[differ], initial=0.0))
                    max_abs = float(np.nanmax(np.abs(xv - yv)[differ], initial=0.0))
                else:
                    differ = ~((x.astype(str) == y.astype(str)).to_numpy() | both_nan)
                    max_rel = max_abs = float("nan")
                out.append({"experiment": csv.parent.name, "algorithm": alg, "column": col, "rows": int(rows.sum()),
                            "differ": int(differ.sum()), "max_rel": max_rel, "max_abs": max_abs})
    return pd.DataFrame(out, columns=["experiment", "algorithm", "column", "rows", "differ", "max_rel", "max_abs"])


def bound_of(bounds: dict[str, float], experiment: str, algorithm: str, column: str) -> float:
    """The most specific of ``experiment:algorithm/column``, ``experiment/column``,
    ``experiment:algorithm`` and ``experiment`` in ``bounds``; 0 when none is."""
    for key in (f"{experiment}:{algorithm}/{column}", f"{experiment}/{column}", f"{experiment}:{algorithm}",
                experiment):
        if key in bounds:
            return bounds[key]
    return 0.0


def outside_bounds(diff: pd.DataFrame, bounds: dict[str, float]) -> list[str]:
    """The comparisons of :func:`compare_runs` that exceed their bound (:func:`bound_of`); a text
    column may differ only where the bound is infinite."""
    bad = []
    for r in diff.itertuples():
        if r.differ == 0:
            continue
        bound = bound_of(bounds, r.experiment, r.algorithm, r.column)
        where = f"{r.experiment} {r.algorithm} {r.column}: {r.differ} of {r.rows} run(s) differ"
        if math.isnan(r.max_rel):
            if not math.isinf(bound):
                bad.append(where + " (text)")
        elif not r.max_rel <= bound:
            bad.append(where + f", by up to {r.max_rel:.3g} relative (bound {bound:g})")
    return bad


# The cross-machine test's runs: every experiment family and every engine that produces a result,
# small enough to run twice in seconds (config, seeds, variants, --set items).
SUBSET: list[tuple[str, int, list[str], list[str]]] = [
    ("exp1.yaml", 2, ["current-to-rand/1"], []),
    ("exp4.yaml", 2, [], ["plant.t_final=1.5"]),
    ("benchmarks.yaml", 1, ["nsga2", "pso", "zdt3:rand/1/bin", "tnk:rand/1/bin"], ["optimiser.evaluations=2000"]),
    ("cvt_goal_attainment.yaml", 1, [], ["algorithms[0].protocols=[table_II]"]),
    ("cvt_mde.yaml", 1, [], ["optimiser.NP=40", "optimiser.G_max=15"]),
]


def run_subset(configs: Path, out: Path) -> None:
    """Run :data:`SUBSET` from the config folder ``configs`` into ``out`` (one process, jobs 1)."""
    from motorde.runner.runner import run_experiment

    for name, seeds, variants, sets in SUBSET:
        run_experiment(str(Path(configs) / name), out=str(out), seeds=seeds, variants=variants or None, jobs=1,
                       sets=sets or None)


def _tokens(text: str) -> tuple[list[str], list[str]]:
    return _NUMBER.split(text), _NUMBER.findall(text)


def _numbers_close(a: str, b: str, rtol: float) -> bool:
    if a == b:
        return True
    try:
        x, y = float(a), float(b)
    except ValueError:
        return False
    return math.isclose(x, y, rel_tol=rtol, abs_tol=0.0)


def compare_text(a: str, b: str, rtol: float) -> str | None:
    """None when the texts are equal but for numbers within ``rtol``; else where they part."""
    (ta, na), (tb, nb) = _tokens(a), _tokens(b)
    if ta != tb:
        for x, y in zip(ta, tb):
            if x != y:
                return f"text differs: {x[:40]!r} against {y[:40]!r}"
        return "one text is longer"
    for x, y in zip(na, nb):
        if not _numbers_close(x, y, rtol):
            return f"{x} against {y}"
    return None


def compare_reports(a: Path, b: Path, rtol: float) -> list[str]:
    """Differences between two report folders (file names, then contents; see the module)."""
    fa = {p.relative_to(a).as_posix(): p for p in sorted(Path(a).rglob("*")) if p.is_file()}
    fb = {p.relative_to(b).as_posix(): p for p in sorted(Path(b).rglob("*")) if p.is_file()}
    out = [f"{k}: only in {a}" for k in sorted(fa.keys() - fb.keys())]
    out += [f"{k}: only in {b}" for k in sorted(fb.keys() - fa.keys())]
    for k in sorted(fa.keys() & fb.keys()):
        x, y = fa[k].read_bytes(), fb[k].read_bytes()
        if x == y:
            continue
        if fa[k].suffix in TEXT_SUFFIXES:
            why = compare_text(x.decode("utf-8", "replace"), y.decode("utf-8", "replace"), rtol)
            if why:
                out.append(f"{k}: {why}")
        else:
            out.append(f"{k}: bytes differ")
    return out
