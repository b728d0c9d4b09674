"""Cross-machine verdicts (issue 20): a fixed set of short runs (``portability.SUBSET``: every
family and engine) computed natively and as the CPU level below this one computes
(``portability.emulation``: numpy's dispatch and glibc's variants of that level) agree within the
documented bound (``portability.BOUNDS``), and so do the claims computed from them."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

from motorde.analysis import portability

ROOT = Path(__file__).resolve().parents[2]
NATIVE = portability.current_level()  # under make test-emulated: the level emulated, and one below it here
EMULATED = portability.emulation(NATIVE)


def _subset(out: Path, env: dict) -> None:
    code = ("import sys; from pathlib import Path; from motorde.analysis.portability import run_subset; "
            "run_subset(Path(sys.argv[1]), Path(sys.argv[2]))")
    full = {**os.environ, **env}
    p = subprocess.run([sys.executable, "-c", code, str(ROOT / "configs"), str(out)], env=full,
                       capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]


def _claims(results: Path, env: dict) -> pd.DataFrame:
    p = subprocess.run([str(Path(sys.executable).parent / "motorde"), "stats", str(results), "--out",
                        str(results / "report"), "--no-figures", "--quiet", "--n-boot", "100"],
                       env={**os.environ, **env}, capture_output=True, text=True, timeout=600)
    assert p.returncode == 0, p.stderr[-3000:]
    return pd.read_csv(results / "report" / "claims.csv")


@pytest.fixture(scope="module")
def folders(tmp_path_factory):
    if EMULATED is None:
        pytest.skip(f"no lower CPU level to emulate on {NATIVE}")
    base = tmp_path_factory.mktemp("cpu")
    _subset(base / "native", {})
    _subset(base / "emulated", EMULATED[1])
    return base / "native", base / "emulated"


def test_the_emulated_runs_report_another_platform(folders):
    native, emulated = folders
    a = pd.read_csv(native / "exp1" / "runs.csv")
    b = pd.read_csv(emulated / "exp1" / "runs.csv")
    assert a["platform"].nunique() == 1 and b["platform"].nunique() == 1
    assert a["platform"].iloc[0] != b["platform"].iloc[0]  # the emulation is seen by the fingerprint


def test_per_run_numbers_agree_within_the_documented_bound(folders):
    native, emulated = folders
    diff = portability.compare_runs(native, emulated)
    assert set(diff["experiment"]) == {Path(c).stem for c, *_ in portability.SUBSET}
    assert diff["rows"].min() > 0
    bounds = portability.BOUNDS[(NATIVE, EMULATED[0])]
    assert portability.outside_bounds(diff, bounds) == []


def test_the_claims_agree(folders):
    native, emulated = folders
    a = _claims(native, {})
    b = _claims(emulated, EMULATED[1])
    assert len(a) > 0
    assert a[["claim", "verdict"]].equals(b[["claim", "verdict"]])


def test_emulate_script_runs_a_command_under_the_lower_levels_environment():
    """scripts/emulate.py (make test-emulated): the child sees the emulation's variables, or, on a
    machine with no lower level, the environment as it was; a level not below this one is refused."""
    code = "import json, os; print(json.dumps({k: os.environ.get(k) for k in ('NPY_DISABLE_CPU_FEATURES', 'GLIBC_TUNABLES')}))"
    p = subprocess.run([sys.executable, str(ROOT / "scripts" / "emulate.py"), "--", sys.executable, "-c", code],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    seen = json.loads(p.stdout)
    if EMULATED is None:
        assert seen == {k: os.environ.get(k) for k in seen} and "no lower CPU level" in p.stderr
    else:
        assert seen == EMULATED[1] and EMULATED[0] in p.stderr
    bad = subprocess.run([sys.executable, str(ROOT / "scripts" / "emulate.py"), "--target", "x86-64-v9", "--", "true"],
                         capture_output=True, text=True, timeout=120)
    assert bad.returncode == 2 and "x86-64-v9" in bad.stderr and "Traceback" not in bad.stderr


def test_the_current_level_follows_an_emulation_environment(monkeypatch):
    native = "x86-64-v4"
    monkeypatch.delenv("GLIBC_TUNABLES", raising=False)
    monkeypatch.delenv("NPY_DISABLE_CPU_FEATURES", raising=False)
    assert portability.current_level(native) == native
    target, env = portability.emulation(native)
    for k, v in env.items():
        monkeypatch.setenv(k, v)
    assert portability.current_level(native) == target == "x86-64-v3"
    assert portability.emulation(portability.current_level(native))[0] == "x86-64-v2"
    monkeypatch.setenv("GLIBC_TUNABLES", "glibc.cpu.hwcaps=-AVX2")  # not one of motorde's emulations
    assert portability.current_level(native) == native
