"""On a clean `git clone`, `motorde stats results/ --out X` gives the committed report
(resolved_config.yaml and the per-run npz are git-ignored; the shipped configs and
results/report/figure_data.npz stand in for them).

Every file's text must be the same, and every number in it the same within RTOL (binary files
byte for byte). The numbers ``stats`` recomputes rather than reads (the CVT designs re-simulated,
Table IV's hypervolume) go through the C library's exp, sin and cos and through BLAS. Measured
(docs/reproduction.md, "Same numbers on another machine"): byte for byte the same on x86-64-v3 and
on this machine computing as an x86-64-v2 one; before OpenBLAS was pinned, the kernels of an
AVX-512 and an AVX2 machine moved them by 1.4e-16 relative (495.15610720604957 against
495.1561072060495). RTOL = 1e-9 leaves seven orders of magnitude for another C library (another
glibc, aarch64) and stays five below the 4 significant digits the tables are read at.
"""
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from motorde.analysis.portability import compare_reports

ROOT = Path(__file__).resolve().parents[2]
RTOL = 1e-9


@pytest.fixture(scope="module")
def clone(tmp_path_factory):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    dest = tmp_path_factory.mktemp("clone") / "repo"
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(dest)], check=True, timeout=300)
    _share_kernel_cache(ROOT, dest)
    return dest


def _share_kernel_cache(src: Path, dest: Path) -> None:
    """numba's machine code of this checkout's kernels, for the clone's identical kernel files.

    numba keys its cache on a source file's modification time and size, so a clone would compile
    the CVT kernels that stats re-simulates with (~8 s of CPU) although its sources are the same
    bytes. Only a file whose bytes equal this checkout's gets this checkout's time and cache
    entries; any other is compiled from its own source, as a fresh clone would."""
    for mine in (src / "motorde" / "kernels").rglob("*.py"):
        theirs = dest / mine.relative_to(src)
        if not theirs.is_file() or theirs.read_bytes() != mine.read_bytes():
            continue
        cache = mine.parent / "__pycache__"
        entries = list(cache.glob(f"{mine.stem}.*.nb[ic]")) if cache.is_dir() else []
        if entries:
            (theirs.parent / "__pycache__").mkdir(exist_ok=True)
            for e in entries:
                shutil.copy2(e, theirs.parent / "__pycache__" / e.name)
            st = mine.stat()
            os.utime(theirs, ns=(st.st_atime_ns, st.st_mtime_ns))


def _stats(clone: Path, *args: str) -> subprocess.CompletedProcess:
    # the clone's own code: its cli/ is the motorde_cli package, its root the motorde package
    code = ("import sys, types, importlib.util; sys.path.insert(0, '.');"
            "spec = importlib.util.spec_from_file_location('motorde_cli', 'cli/__init__.py',"
            " submodule_search_locations=['cli']); m = importlib.util.module_from_spec(spec);"
            " sys.modules['motorde_cli'] = m; spec.loader.exec_module(m);"
            " from motorde_cli.main import app; sys.argv = ['motorde'] + sys.argv[1:]; app()")
    return subprocess.run([sys.executable, "-c", code, "stats", "results", "--quiet", *args], cwd=clone,
                          capture_output=True, text=True, timeout=900)


def test_committed_report_is_what_the_committed_runs_give(clone, tmp_path):
    p = _stats(clone, "--out", str(tmp_path / "X"))
    assert p.returncode == 0, p.stderr[-3000:]
    differ = compare_reports(clone / "results" / "report", tmp_path / "X", RTOL)
    assert differ == [], f"{differ[:5]}; regenerate results/report (see README, 'The committed report')"
