"""The machine a run computed on: its fingerprint, and the one library setting motorde pins.

What can move a result's last bits from one machine to another (docs/reproduction.md, "Same
numbers on another machine"):

* the CPU's instruction-set level, through the C library (glibc picks FMA variants of pow, exp,
  sin ... on CPUs with AVX2 and FMA) and through numpy's CPU-dispatched loops (which the code that
  produces results avoids: ``core.portable``);
* the BLAS kernels: OpenBLAS picks them by CPU (Haswell, SkylakeX, Zen ...) unless
  ``OPENBLAS_CORETYPE`` names them. The CVT model's matrix exponential and SLSQP go through BLAS,
  so motorde pins the core type to one every CPU of the architecture can run
  (:data:`PINNED_BLAS_CORE`), before numpy loads OpenBLAS (:func:`pin_blas_core`, called when
  ``motorde`` is imported). The pin wins over an ``OPENBLAS_CORETYPE`` already in the
  environment (some machines set it to their own CPU's core for every program, which would
  move the CVT's numbers without a word); ``MOTORDE_BLAS_CORE`` chooses otherwise
  (:func:`pin_blas_core`), and the fingerprint records the kernels in use;
* the versions of numpy, scipy and numba, which the lock file fixes (README, "Installing").

:func:`fingerprint` records each of these; every run's row carries it (``FINGERPRINT_COLUMNS``),
and ``motorde stats`` / ``compare`` / ``doctor`` say when runs come from different ones.

This module imports nothing at import time beyond the standard library, so that
:func:`pin_blas_core` runs before numpy.
"""
from __future__ import annotations

import functools
import hashlib
import os
import platform as _platform

# OpenBLAS kernels that use no instruction beyond the architecture's baseline and no FMA, so the
# same code runs, and gives the same floats, on every CPU of the architecture. Prescott's are
# SSE3 (every x86-64 CPU since 2005), ARMV8's plain AArch64. The matrices here are at most
# 8 x 8, so the faster kernels would save nothing measurable.
PINNED_BLAS_CORE = {"x86_64": "Prescott", "AMD64": "Prescott", "aarch64": "ARMV8", "arm64": "ARMV8"}

FINGERPRINT_COLUMNS = ["platform", "cpu_isa", "blas_core", "numpy_version", "scipy_version", "numba_version"]


BLAS_CORE_ENV = "MOTORDE_BLAS_CORE"


def pin_blas_core() -> str | None:
    """Set ``OPENBLAS_CORETYPE`` to this architecture's pinned core, and keep numba from
    vectorising math calls through Intel's SVML (whose floats depend on the CPU).

    ``MOTORDE_BLAS_CORE`` (:data:`BLAS_CORE_ENV`) overrides the pin: unset or ``pinned``, the
    core of :data:`PINNED_BLAS_CORE` (over any ``OPENBLAS_CORETYPE`` of the environment);
    ``environment``, ``OPENBLAS_CORETYPE`` as the environment has it (unset: OpenBLAS picks by
    CPU); any other value, that OpenBLAS core name.

    Takes effect only if OpenBLAS (numba) is not loaded yet; numpy loads OpenBLAS on import.
    ``blas_core`` in the fingerprint is what OpenBLAS reports it uses (it names its Prescott
    kernels "Katmai"), so a late pin is visible there.
    """
    choice = os.environ.get(BLAS_CORE_ENV, "pinned").strip() or "pinned"
    if choice == "pinned":
        core = PINNED_BLAS_CORE.get(_platform.machine())
        if core is not None:
            os.environ["OPENBLAS_CORETYPE"] = core
    elif choice != "environment":
        os.environ["OPENBLAS_CORETYPE"] = choice
    os.environ.setdefault("NUMBA_DISABLE_INTEL_SVML", "1")
    return os.environ.get("OPENBLAS_CORETYPE")


def _cpu_flags() -> set[str]:
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as f:
            for line in f:
                if line.startswith(("flags", "Features")):
                    return set(line.split(":", 1)[1].split())
    except OSError:
        pass
    return set()


# x86-64 micro-architecture levels of the psABI (the flags Linux prints for each requirement)
_X86_LEVELS = (
    ("x86-64-v4", {"avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"}),
    ("x86-64-v3", {"avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "abm", "movbe", "xsave"}),
    ("x86-64-v2", {"cx16", "lahf_lm", "popcnt", "pni", "sse4_1", "sse4_2", "ssse3"}),
)


def cpu_isa(flags: set[str] | None = None, machine: str | None = None) -> str:
    """The CPU's instruction-set level: x86-64-v1..v4 on x86-64, the machine name elsewhere
    (with ``+sve`` on AArch64 CPUs that have SVE)."""
    machine = machine or _platform.machine()
    flags = _cpu_flags() if flags is None else flags
    if machine in ("x86_64", "AMD64"):
        for level, need in _X86_LEVELS:
            if need <= flags:
                return level
        return "x86-64-v1" if flags else "x86-64"
    if machine in ("aarch64", "arm64"):
        return "aarch64+sve" if "sve" in flags else "aarch64"
    return machine


def _blas_cores() -> str:
    try:
        from threadpoolctl import threadpool_info

        cores = sorted({str(d.get("architecture") or d.get("internal_api"))
                        for d in threadpool_info() if d.get("user_api") == "blas"})
    except Exception:  # noqa: BLE001 - a fingerprint must never stop a run
        return "unknown"
    return "/".join(cores) or "none"


def _numba_cpu() -> str:
    try:
        from numba.core import config

        if config.CPU_NAME:
            return str(config.CPU_NAME)
        import llvmlite.binding as llvm

        return str(llvm.get_host_cpu_name())
    except Exception:  # noqa: BLE001
        return "unknown"


@functools.cache
def fingerprint() -> dict[str, str]:
    """This process's platform fingerprint: one value per :data:`FINGERPRINT_COLUMNS`, and the
    details that enter ``platform`` (a short hash of all of them) but not the runs table."""
    import numpy as np
    import scipy

    try:
        import numba

        numba_version = numba.__version__
    except ImportError:
        numba_version = "none"
    libc, libc_version = _platform.libc_ver()
    details = {
        "machine": _platform.machine(),
        "cpu_isa": cpu_isa(),
        "blas_core": _blas_cores(),
        "libc": f"{libc} {libc_version}".strip() or "unknown",
        "glibc_tunables": os.environ.get("GLIBC_TUNABLES", ""),
        "numpy_disabled_features": os.environ.get("NPY_DISABLE_CPU_FEATURES", ""),
        "numba_cpu": _numba_cpu(),
        "python_version": _platform.python_version(),
        "numpy_version": np.__version__,
        "scipy_version": scipy.__version__,
        "numba_version": numba_version,
    }
    # numba's target CPU changes the machine code, not the floats (no FMA contraction, no
    # reassociation without fastmath: tests/core/test_machine.py), so it is recorded, not hashed
    hashed = {k: v for k, v in details.items() if k != "numba_cpu"}
    digest = hashlib.sha256(repr(sorted(hashed.items())).encode()).hexdigest()[:12]
    return {"platform": digest, **details}


def row_fingerprint() -> dict[str, str]:
    """The columns every run row carries (:data:`FINGERPRINT_COLUMNS`)."""
    fp = fingerprint()
    return {k: fp[k] for k in FINGERPRINT_COLUMNS}


def describe(fp: dict[str, str]) -> str:
    """One line naming a fingerprint's parts, for the CLI."""
    keys = ("cpu_isa", "blas_core", "numpy_version", "scipy_version", "numba_version")
    parts = [f"{k}={fp.get(k, '?')}" for k in keys if k in fp]
    return f"{fp.get('platform', '?')}: " + ", ".join(parts)
