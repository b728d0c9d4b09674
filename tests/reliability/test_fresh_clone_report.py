"""On a clean `git clone`, `motorde stats results/ --out X` gives the committed report byte for byte
(resolved_config.yaml and the per-run npz are git-ignored; the shipped configs and
results/report/figure_data.npz stand in for them)."""
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


def _files(d: Path) -> dict[str, bytes]:
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


@pytest.fixture(scope="module")
def clone(tmp_path_factory):
    if shutil.which("git") is None or not (ROOT / ".git").exists():
        pytest.skip("not a git checkout")
    dest = tmp_path_factory.mktemp("clone") / "repo"
    subprocess.run(["git", "clone", "--quiet", str(ROOT), str(dest)], check=True, timeout=300)
    return dest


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
    committed, fresh = _files(clone / "results" / "report"), _files(tmp_path / "X")
    assert sorted(fresh) == sorted(committed), "regenerate results/report (see README, 'The committed report')"
    differ = [k for k in committed if committed[k] != fresh[k]]
    assert differ == [], f"{differ[:5]} differ; regenerate results/report from a clean HEAD"
