"""``core.machine``: the instruction-set level, the pinned OpenBLAS kernels, the fingerprint."""
import json
import os
import subprocess
import sys

import pytest

from motorde.core import machine

V2 = {"cx16", "lahf_lm", "popcnt", "pni", "sse4_1", "sse4_2", "ssse3"}
V3 = V2 | {"avx", "avx2", "bmi1", "bmi2", "f16c", "fma", "abm", "movbe", "xsave"}
V4 = V3 | {"avx512f", "avx512bw", "avx512cd", "avx512dq", "avx512vl"}


@pytest.mark.parametrize("flags, level", [(V4, "x86-64-v4"), (V3, "x86-64-v3"), (V2, "x86-64-v2"),
                                          ({"sse2", "fpu"}, "x86-64-v1"), (V3 - {"fma"}, "x86-64-v2"),
                                          (V4 - {"avx512vl"}, "x86-64-v3")])
def test_x86_levels_follow_the_psabi(flags, level):
    assert machine.cpu_isa(set(flags), "x86_64") == level


def test_other_architectures():
    assert machine.cpu_isa({"fp", "asimd"}, "aarch64") == "aarch64"
    assert machine.cpu_isa({"fp", "asimd", "sve"}, "aarch64") == "aarch64+sve"
    assert machine.cpu_isa(set(), "riscv64") == "riscv64"


def _child(code: str, **env) -> dict:
    full = {k: v for k, v in os.environ.items() if k not in ("OPENBLAS_CORETYPE", "NUMBA_DISABLE_INTEL_SVML")}
    full.update(env)
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=full, timeout=120)
    assert out.returncode == 0, out.stderr[-2000:]
    return json.loads(out.stdout)


PROBE = ("import json, motorde, numpy, os; from motorde.core.machine import fingerprint; "
         "print(json.dumps({**fingerprint(), 'env': os.environ.get('OPENBLAS_CORETYPE')}))")


@pytest.mark.skipif(machine.PINNED_BLAS_CORE.get(os.uname().machine) is None, reason="no pinned core here")
def test_importing_motorde_first_pins_openblas_whatever_the_cpu():
    pinned = machine.PINNED_BLAS_CORE[os.uname().machine]
    auto = _child(PROBE)
    forced = _child(PROBE, OPENBLAS_CORETYPE=pinned)
    assert auto["env"] == pinned
    # the kernels OpenBLAS reports using are the pinned ones, not the ones it would pick for this CPU
    assert auto["blas_core"] == forced["blas_core"] != "unknown"
    assert auto["platform"] == forced["platform"]


@pytest.mark.skipif(machine.PINNED_BLAS_CORE.get(os.uname().machine) is None, reason="no pinned core here")
def test_the_pin_wins_over_the_environments_core_type():
    # a machine that sets OPENBLAS_CORETYPE to its own CPU's core for every program (seen: Haswell)
    # would otherwise compute the CVT on other kernels than every other machine
    pinned = machine.PINNED_BLAS_CORE[os.uname().machine]
    got = _child(PROBE, OPENBLAS_CORETYPE="Sandybridge")
    assert got["env"] == pinned and got["blas_core"] == _child(PROBE)["blas_core"]


def test_motorde_blas_core_chooses_otherwise():
    assert _child(PROBE, OPENBLAS_CORETYPE="Sandybridge", MOTORDE_BLAS_CORE="environment")["env"] == "Sandybridge"
    assert _child(PROBE, MOTORDE_BLAS_CORE="environment")["env"] is None  # _child drops the variable
    named = _child(PROBE, OPENBLAS_CORETYPE="Prescott", MOTORDE_BLAS_CORE="Sandybridge")
    assert named["env"] == "Sandybridge" and named["blas_core"] == "Sandybridge"


def test_this_process_runs_the_pinned_kernels():
    # tests/conftest.py imports motorde before any test module imports numpy, as the CLI does
    fp = machine.fingerprint()
    assert os.environ.get("OPENBLAS_CORETYPE") == machine.PINNED_BLAS_CORE.get(os.uname().machine, os.environ.get(
        "OPENBLAS_CORETYPE"))
    assert fp["blas_core"] != "unknown"
    assert set(machine.row_fingerprint()) == set(machine.FINGERPRINT_COLUMNS)


def test_fingerprint_hash_covers_what_moves_floats():
    a = _child(PROBE)
    b = _child(PROBE, GLIBC_TUNABLES="glibc.cpu.hwcaps=-AVX2")
    assert a["platform"] != b["platform"]  # another libm variant: another fingerprint
    c = _child(PROBE, NUMBA_CPU_NAME="generic")
    assert c["numba_cpu"] == "generic" and c["platform"] == a["platform"]  # codegen target: same floats


def test_describe_names_the_parts():
    text = machine.describe({"platform": "abc", "cpu_isa": "x86-64-v3", "blas_core": "Katmai",
                             "numpy_version": "2", "scipy_version": "1", "numba_version": "0"})
    assert text.startswith("abc: cpu_isa=x86-64-v3, blas_core=Katmai")
