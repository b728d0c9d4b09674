"""kernels.cache: numba's cache directory is keyed on every kernel source, so an edit to one file
recompiles the functions of other files that call it, and an unchanged tree loads its machine code.

The end-to-end cases run in fresh interpreters on a copy of the package in tmp_path: the real
``motorde/kernels/__init__.py`` and ``cache.py``, and two small kernel files, ``rng.py`` with a
jitted function and ``loop.py`` whose jitted function inlines it. numba on its own keys a cached
function on its own file only, so after an edit to ``rng.py`` it would load ``loop.py``'s stale
machine code (the last case shows that it does, without the keyed directory).
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from motorde.kernels import cache

KERNELS = Path(cache.__file__).resolve().parent

RNG = """from numba import njit


@njit(cache=True, inline="always")
def draw():
    return {value}
"""
LOOP = """from numba import njit

from motorde.kernels.rng import draw


@njit(cache=True)
def run():
    return draw() + 10
"""
PROBE = """import json, os
from motorde.kernels import loop
value = loop.run()
print(json.dumps({"value": value, "hits": sum(loop.run.stats.cache_hits.values()),
                  "dir": os.environ.get("NUMBA_CACHE_DIR")}))
"""


def _tree(root: Path, keyed: bool = True) -> Path:
    """A copy of the kernels package with the two small kernel files, draw() returning 1; -> the
    import root."""
    pkg = root / "motorde" / "kernels"
    pkg.mkdir(parents=True)
    (root / "motorde" / "__init__.py").write_text("")
    shutil.copy(KERNELS / "cache.py", pkg / "cache.py")
    if keyed:
        shutil.copy(KERNELS / "__init__.py", pkg / "__init__.py")
    else:  # numba's own cache: beside each file, keyed on that file alone
        (pkg / "__init__.py").write_text("")
    _edit(root, 1)
    (pkg / "loop.py").write_text(LOOP)
    return root


def _edit(root: Path, value: int) -> None:
    """rng.py's draw() returns value; nothing else is written (loop.py keeps its time and size)."""
    (root / "motorde" / "kernels" / "rng.py").write_text(RNG.format(value=value))


def _run(root: Path, base: Path | None) -> dict:
    env = {k: v for k, v in os.environ.items() if k != cache.ENV}
    if base is not None:
        env[cache.ENV] = str(base)
    # run from outside the tree: the working directory (first on sys.path) is always resolved, so
    # only PYTHONPATH decides the spelling of the path the package is imported by
    p = subprocess.run([sys.executable, "-c", PROBE], cwd=root.parent, env={**env, "PYTHONPATH": str(root)},
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr[-3000:]
    return json.loads(p.stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("user_base", [False, True], ids=["default-base", "NUMBA_CACHE_DIR"])
def test_an_edit_to_a_called_file_recompiles_and_an_unchanged_tree_hits(tmp_path, user_base):
    root = _tree(tmp_path / "src")
    base = tmp_path / "numba-cache" if user_base else None
    first = _run(root, base)
    again = _run(root, base)
    assert (first["value"], first["hits"]) == (11, 0)
    assert (again["value"], again["hits"]) == (11, 1), "an unchanged tree must load its machine code"
    assert again["dir"] == first["dir"]
    expected_base = base if user_base else root / "motorde" / "kernels" / "__pycache__" / "numba"
    assert Path(first["dir"]).parent == expected_base

    _edit(root, 2)  # loop.py, whose run() inlines draw(), is untouched
    edited = _run(root, base)
    assert (edited["value"], edited["hits"]) == (12, 0), "the caller in loop.py kept stale machine code"
    assert edited["dir"] != first["dir"]
    _edit(root, 1)
    assert _run(root, base) == first | {"hits": 1}, "the first tree's directory is still there"


def test_a_tree_reached_through_a_symlink_shares_its_cache(tmp_path):
    # numba names the cache folder after the file's directory as imported: the package loads its
    # modules from the resolved path, so a linked spelling of the same tree finds its machine code
    root = _tree(tmp_path / "src")
    link = tmp_path / "link"
    link.symlink_to(root, target_is_directory=True)
    base = tmp_path / "numba-cache"
    assert _run(root, base)["hits"] == 0
    key = cache.source_key(root / "motorde" / "kernels")
    assert _run(link, base) == {"value": 11, "hits": 1, "dir": str(base / key)}


def test_without_the_keyed_directory_numba_keeps_the_stale_caller(tmp_path):
    # why the key exists: numba checks loop.py's own time and size, which the edit left alone
    root = _tree(tmp_path / "src", keyed=False)
    assert _run(root, None)["value"] == 11
    _edit(root, 2)
    assert _run(root, None) == {"value": 11, "hits": 1, "dir": None}


def test_the_key_covers_every_source_file(tmp_path):
    pkg = tmp_path / "k"
    (pkg / "dc").mkdir(parents=True)
    (pkg / "a.py").write_text("x = 1\n")
    (pkg / "dc" / "b.py").write_text("y = 2\n")
    key = cache.source_key(pkg)
    assert len(key) == cache.KEY_LENGTH and cache.source_key(pkg) == key
    (pkg / "dc" / "b.py").write_text("y = 3\n")
    assert cache.source_key(pkg) != key, "a file in a subpackage"
    (pkg / "dc" / "b.py").write_text("y = 2\n")
    assert cache.source_key(pkg) == key
    (pkg / "notes.txt").write_text("not a source")
    assert cache.source_key(pkg) == key, "only the .py files"
    (pkg / "dc" / "b.py").rename(pkg / "dc" / "c.py")
    assert cache.source_key(pkg) != key, "a renamed file"


def test_the_directory_is_the_users_base_or_kept_when_already_keyed(tmp_path):
    key = "0123456789abcdef"
    assert cache.cache_dir(key, {}) == cache.PACKAGE / "__pycache__" / "numba" / key
    assert cache.cache_dir(key, {cache.ENV: str(tmp_path)}) == tmp_path / key
    # a worker inherits its parent's keyed directory and keeps it, not tmp_path/key/key
    assert cache.cache_dir(key, {cache.ENV: str(tmp_path / key)}) == tmp_path / key
    assert cache.cache_dir(key, {cache.ENV: ""}) == cache.PACKAGE / "__pycache__" / "numba" / key


def test_importing_the_package_pointed_numba_here():
    from numba.core import config

    assert config.CACHE_DIR == os.environ[cache.ENV]
    assert Path(config.CACHE_DIR).name == cache.source_key()
