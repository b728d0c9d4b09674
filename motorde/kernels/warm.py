"""Compile every kernel signature the project calls, so that numba's on-disk cache is filled.

``python -m motorde.kernels.warm`` (run by ``make venv``): each compiled entry point is called
once on tiny inputs with exactly the argument types its callers pass (checked by
``tests/kernels/test_kernel_warmup.py``, which fails if a real run still compiles something
after warming). The machine code goes to numba's cache: ``$NUMBA_CACHE_DIR`` when set, otherwise
the ``__pycache__`` folder beside each kernel file (``motorde/kernels/__pycache__/*.nbi, *.nbc``).
numba keys that cache on the source file's modification time and size, so editing a kernel file
(or a fresh clone, which sets new times) invalidates it: warm again after such a change.

This module imports nothing of the project outside ``motorde.kernels``.
"""
from __future__ import annotations

import os
import sys
import time
from pathlib import Path

import numpy as np


def warm_dc() -> None:
    """``dc_kernels.run_closed_loop`` (the whole DC-motor run, on the inline stream and on the
    Generator) and ``evaluate_window`` as the Exp 4 window problem calls it."""
    from motorde.kernels import dc_kernels as K

    n, nw, NP = 6, 2, 5
    iopt = np.zeros(K.N_IOPT, np.int64)
    iopt[K.I_NP], iopt[K.I_GMAX], iopt[K.I_NW], iopt[K.I_N] = NP, 1, nw, n
    iopt[K.I_MUT], iopt[K.I_CROSS], iopt[K.I_NIDX], iopt[K.I_NEED_ORDER] = K.MUT_CURRENT_TO_RAND_1, K.CROSS_BIN, 3, 1
    iopt[K.I_MEM], iopt[K.I_REEVAL], iopt[K.I_NSEEDMAX], iopt[K.I_VIOL] = 1, 1, 2, K.VM_MAGNITUDE
    fopt = np.zeros(K.N_FOPT)
    fopt[K.F_DT], fopt[K.F_UMIN], fopt[K.F_UMAX], fopt[K.F_F], fopt[K.F_K] = 1e-3, -24.0, 24.0, 0.5, 0.4
    fopt[K.F_CR], fopt[K.F_W1], fopt[K.F_W2], fopt[K.F_ETA], fopt[K.F_ALPHA] = 0.9, 0.5, 0.5, 2.0, 0.5
    fopt[K.F_DIVERGE] = 1e9
    lower, upper = np.full(6, 0.5), np.full(6, 2.0)
    st = K.pcg_state(np.random.Generator(np.random.PCG64(0)))  # the inline stream, as dc_motor_fast
    K.run_closed_loop(st, iopt, fopt, np.zeros(3), np.zeros((n + 1, 3)), np.zeros(3), np.ones((n + 1, 6)),
                      lower, upper, np.full(nw + 1, 1e-3), np.ones(K.N_CON), True)
    # today's engine on the Generator, the baseline of bench/bench_dc_motor.py and of
    # tests/kernels/test_dc_simd.py (compiled here so neither pays the compile)
    K.run_closed_loop(np.random.Generator(np.random.PCG64(0)), iopt, fopt, np.zeros(3), np.zeros((n + 1, 3)),
                      np.zeros(3), np.ones((n + 1, 6)), lower, upper, np.full(nw + 1, 1e-3), np.ones(K.N_CON), False)
    # Exp 4 (problems.dc_window._evaluate_numba): int violation code, Python-float bounds of u
    P = np.ones((3, 6))
    for over in (False, True):
        m = nw if over else 0
        K.evaluate_window(P, 3, np.zeros(3), np.zeros(nw), np.zeros((nw, 3)), np.full(nw + 1, 1e-3), 1e-3,
                          np.zeros(3), 0.0, np.ones(6), np.zeros(6), False, 0.5, 1.0, 0.1, 10.0, 1.0, 0,
                          lower, upper, -24.0, 24.0, 1, np.ones(K.N_CON), over, np.zeros((m, 3)), np.zeros(m),
                          np.ones((m, 6)), np.empty((3, 2)), np.empty((3, K.N_CON)), np.empty(3),
                          np.empty(3, np.bool_))


def warm_moo() -> None:
    """Exp 4: ``dc_kernels.run_closed_loop_moo`` (NSGA-II and PSO, the whole run; one signature
    serves both) as ``families.dc_motor.fast`` calls it, and the ranking kernels of
    ``optimisers.nsga2`` with engine "numba" (the Python-loop baseline)."""
    from motorde.kernels import dc_kernels as K
    from motorde.kernels import moo_kernels as M

    J = np.array([[1.0, 2.0], [2.0, 1.0], [3.0, 3.0]])
    M.crowding_finite(J, M.nondominated_rank(J))
    n, nw, NP = 6, 2, 5
    iopt = np.zeros(K.N_IOPT, np.int64)
    iopt[K.I_NP], iopt[K.I_GMAX], iopt[K.I_NW], iopt[K.I_N], iopt[K.I_VIOL] = NP, 1, nw, n, K.VM_MAGNITUDE
    fopt = np.zeros(K.N_FOPT)
    fopt[K.F_DT], fopt[K.F_UMIN], fopt[K.F_UMAX], fopt[K.F_W1], fopt[K.F_W2] = 1e-3, -24.0, 24.0, 0.5, 0.5
    fopt[K.F_ETA], fopt[K.F_ALPHA], fopt[K.F_DIVERGE] = 2.0, 0.5, 1e9
    mopt = np.zeros(K.N_MOPT)
    mopt[K.M_GMAX], mopt[K.M_ETA_C], mopt[K.M_P_C], mopt[K.M_P_VAR], mopt[K.M_ETA_M] = 1, 20.0, 0.9, 0.5, 20.0
    mopt[K.M_P_M], mopt[K.M_CHI], mopt[K.M_PHI1], mopt[K.M_PHI2], mopt[K.M_VMAX] = 1 / 6, 0.7, 2.0, 2.0, 1.0
    mopt[K.M_CAP] = NP
    lower, upper = np.full(6, 0.5), np.full(6, 2.0)
    for algo in (K.ALGO_NSGA2, K.ALGO_PSO):
        mopt[K.M_ALGO] = algo
        st = K.pcg_state(np.random.Generator(np.random.PCG64(0)))
        K.run_closed_loop_moo(st, iopt, fopt, mopt, np.zeros(3), np.zeros((n + 1, 3)), np.zeros(3),
                              np.ones((n + 1, 6)), lower, upper, np.full(nw + 1, 1e-3), np.ones(K.N_CON))


def warm_cvt() -> None:
    """CVT: the population kernel (float) and the sequential one (float, small batches, and
    complex128, the complex-step sensitivities)."""
    from motorde.kernels import cvt as C

    c = np.zeros(11)
    c[5], c[6], c[7], c[9] = 1000.0, 0.2, 0.05, 1.0
    E, G1, G2 = np.eye(3), np.zeros((3, 2)), np.zeros((3, 2))
    X = np.tile(np.array([30.0, 0.002, 0.025, 0.06, 5.0, 0.1]), (2, 1))
    C.simulate_population(X, c, np.zeros(4), E, G1, G2, 1e-3, 2, np.empty((2, 2)))
    C.simulate_kernel(X, c, np.zeros(4), E, G1, G2, 1e-3, 2, np.empty((2, 2)))
    Z = X.astype(np.complex128)
    C.simulate_kernel(Z, c, np.zeros(4), E, G1, G2, 1e-3, 2, np.empty((2, 2), np.complex128))


def warm_libm() -> None:
    """``kernels.libm`` (its ufuncs compile on import), and the check that numba calls the C
    library's math functions one by one rather than Intel's SVML vectors, whose floats depend
    on the CPU (``core.machine.pin_blas_core`` sets NUMBA_DISABLE_INTEL_SVML)."""
    from numba.core import config

    from motorde.kernels import libm

    libm.sin(np.zeros(2)), libm.cos(np.zeros(2)), libm.arctan2(np.zeros(2), np.ones(2))
    if config.USING_SVML:
        raise RuntimeError("numba uses Intel's SVML here: set NUMBA_DISABLE_INTEL_SVML=1 (results would "
                           "depend on the CPU)")


WARMERS = {"dc": warm_dc, "moo": warm_moo, "cvt": warm_cvt, "libm": warm_libm}


def cache_location() -> str:
    """Where numba writes the machine code of these kernels."""
    from numba.core.config import CACHE_DIR

    return CACHE_DIR or str(Path(__file__).resolve().parent / "__pycache__")


def main(argv: list[str] | None = None) -> int:
    names = (argv if argv is not None else sys.argv[1:]) or list(WARMERS)
    t_all = time.perf_counter()
    for name in names:
        t0 = time.perf_counter()
        WARMERS[name]()
        print(f"motorde kernels: {name} ready ({time.perf_counter() - t0:.1f} s)")
    print(f"motorde kernels: numba cache in {cache_location()} "
          f"({time.perf_counter() - t_all:.1f} s; NUMBA_CACHE_DIR={os.environ.get('NUMBA_CACHE_DIR', 'unset')})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
