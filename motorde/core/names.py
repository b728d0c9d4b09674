"""File names built from data: run ids, algorithm, variant and experiment names read from a
runs.csv or a results folder are made plain file names that stay inside their folder."""
from __future__ import annotations

import hashlib
import re
from pathlib import Path

from motorde.core.errors import UserError

_PLAIN = re.compile(r"[A-Za-z0-9_.=+-]{1,200}")


def safe_name(name: str) -> bool:
    """Whether ``name`` is a plain file name: ASCII letters, digits and ``_.=+-`` only, not hidden,
    at most 200 characters. Every run id and report file motorde itself writes is one."""
    return bool(_PLAIN.fullmatch(name)) and not name.startswith(".")


def file_slug(name: str) -> str:
    """``name`` as a plain file name (see :func:`safe_name`): a plain name is kept; otherwise the
    other characters become ``-`` and a hash of the original is added, so two names never share
    a file (``../../x`` -> ``x-<hash>``)."""
    if safe_name(name):
        return name
    slug = re.sub(r"[^A-Za-z0-9_.=+-]+", "-", name).lstrip(".-")[:150] or "file"
    return f"{slug}-{hashlib.sha256(name.encode('utf-8', 'surrogatepass')).hexdigest()[:12]}"


def inside(folder: Path, name: str) -> Path:
    """``folder / name`` after checking that it is a file directly inside ``folder`` (UserError
    otherwise: an absolute name, a path of several parts, ``..``)."""
    folder = Path(folder)
    path = folder / name
    if Path(name).is_absolute() or len(Path(name).parts) != 1 or name in (".", "..") \
            or path.resolve().parent != folder.resolve():
        raise UserError(f"{name!r}: not a file name inside {folder}")
    return path
