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
    """numba's machine code of this checkout's kernels, for a clone whose kernel sources are the
    same bytes: into the clone's own cache directory (``<clone>/.numba``, the base of
    ``kernels.cache``), under the folder names numba gives the clone's kernel folders.

    numba names a cache folder after the kernel folder's path and checks each source file's
    modification time and size, so a clone would compile the CVT kernels that stats re-simulates
    with (~8 s of CPU). With other kernel sources (another key) nothing is shared, and the clone
    compiles from its own source, as a fresh clone does."""
    from numba.core import config
    from numba.core.caching import _CacheLocator

    from motorde.kernels import cache as kernel_cache

    mine_pkg, theirs_pkg = src / "motorde" / "kernels", dest / "motorde" / "kernels"
    key = kernel_cache.source_key(mine_pkg)
    if kernel_cache.source_key(theirs_pkg) != key:
        return
    have, want = Path(config.CACHE_DIR), dest / ".numba" / key
    for mine in mine_pkg.rglob("*.py"):
        theirs = theirs_pkg / mine.relative_to(mine_pkg)
        st = mine.stat()
        os.utime(theirs, ns=(st.st_atime_ns, st.st_mtime_ns))  # the stamp numba checks
    for folder in {p.parent for p in mine_pkg.rglob("*.py")}:
        cached = have / _CacheLocator.get_suitable_cache_subpath(str(folder / "x.py"))
        if cached.is_dir():
            theirs = theirs_pkg / folder.relative_to(mine_pkg)
            shutil.copytree(cached, want / _CacheLocator.get_suitable_cache_subpath(str(theirs / "x.py")))


def _stats(clone: Path, *args: str) -> subprocess.CompletedProcess:
    # the clone's own code: its cli/ is the motorde_cli package, its root the motorde package
    code = ("import sys, types, importlib.util; sys.path.insert(0, '.');"
            "spec = importlib.util.spec_from_file_location('motorde_cli', 'cli/__init__.py',"
            " submodule_search_locations=['cli']); m = importlib.util.module_from_spec(spec);"
            " sys.modules['motorde_cli'] = m; spec.loader.exec_module(m);"
            " from motorde_cli.main import app; sys.argv = ['motorde'] + sys.argv[1:]; app()")
    env = {**os.environ, "NUMBA_CACHE_DIR": str(clone / ".numba")}  # the clone's own (_share_kernel_cache)
    return subprocess.run([sys.executable, "-c", code, "stats", "results", "--quiet", *args], cwd=clone, env=env,
                          capture_output=True, text=True, timeout=900)


def test_committed_report_is_what_the_committed_runs_give(clone, tmp_path):
    p = _stats(clone, "--out", str(tmp_path / "X"))
    assert p.returncode == 0, p.stderr[-3000:]
    differ = compare_reports(clone / "results" / "report", tmp_path / "X", RTOL)
    assert differ == [], f"{differ[:5]}; regenerate results/report (see README, 'The committed report')"
