"""numba's on-disk cache, keyed on every source file of ``motorde.kernels``.

numba's ``cache=True`` checks only the modification time and size of the file a function is
defined in. A kernel that calls (and inlines) a function of another file would keep its stale
machine code after that other file is edited: ``loop.closed_loop`` would go on running the old
``rng.pcg_next64``. So the cache lives in a directory named after a hash of all the package's
sources, ``<base>/<key>``: an edit to any of them gives a new key and an empty directory, in which
everything compiles afresh; an unchanged tree finds its machine code again.

``<base>`` is ``$NUMBA_CACHE_DIR`` when the user sets it, otherwise ``__pycache__/numba`` beside
this file. :func:`configure` runs when ``motorde.kernels`` is imported, before any kernel module
is, since numba reads the cache directory when a function is decorated. It sets the environment
variable (numba reloads its config from the environment when that changes, and a subprocess, a
parallel worker, inherits the keyed directory, which it recognises by its name and keeps) and,
when numba is already loaded, numba's config.

This module imports nothing of the project.
"""
from __future__ import annotations

import hashlib
import os
import sys
from collections.abc import Mapping
from pathlib import Path

PACKAGE = Path(__file__).resolve().parent
ENV = "NUMBA_CACHE_DIR"
KEY_LENGTH = 16  # hex digits of sha256: 64 bits, against a handful of trees on one machine


def source_key(package: Path = PACKAGE) -> str:
    """A hash of every ``.py`` file under ``package``: their paths relative to it, and contents."""
    h = hashlib.sha256()
    for path in sorted(package.rglob("*.py")):
        h.update(path.relative_to(package).as_posix().encode())
        h.update(b"\0")
        h.update(path.read_bytes())
        h.update(b"\0")
    return h.hexdigest()[:KEY_LENGTH]


def cache_dir(key: str, environ: Mapping[str, str] = os.environ) -> Path:
    """``<base>/<key>``: base the user's ``$NUMBA_CACHE_DIR``, or ``__pycache__/numba`` here. A
    ``$NUMBA_CACHE_DIR`` that already ends in ``key`` was set by :func:`configure` of a parent
    process on the same sources, and is kept as it is."""
    given = environ.get(ENV, "")
    if given:
        base = Path(given)
        return base if base.name == key else base / key
    return PACKAGE / "__pycache__" / "numba" / key


def configure() -> Path:
    """Point numba's cache at the directory of this tree's sources; returns it. numba reads the
    variable when it is first imported; when it was imported before, its config is set as well
    (without importing numba here, so that ``motorde.kernels.twins`` stays light)."""
    where = cache_dir(source_key())
    os.environ[ENV] = str(where)
    config = sys.modules.get("numba.core.config")
    if config is not None:
        config.CACHE_DIR = str(where)
    return where
