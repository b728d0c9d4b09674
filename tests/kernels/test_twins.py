"""kernels.twins: every compiled function has a row (or is a named part of one), and every row's
reference and test exist."""
from __future__ import annotations

import ast
import importlib
import pkgutil
from pathlib import Path

import pytest
from numba.core.registry import CPUDispatcher

import motorde.kernels
from motorde.kernels.twins import PARTS, TWINS

ROOT = Path(__file__).resolve().parents[2]


def _resolve(dotted: str):
    """The object a dotted path names: the longest importable module prefix, then attributes."""
    parts = dotted.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ImportError:
            continue
        for name in parts[i:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(dotted)


def _compiled_functions() -> set[str]:
    """module.function of every public numba dispatcher defined in motorde.kernels."""
    out = set()
    for info in pkgutil.walk_packages(motorde.kernels.__path__, "motorde.kernels."):
        mod = importlib.import_module(info.name)
        for name, obj in vars(mod).items():
            if isinstance(obj, CPUDispatcher) and obj.__module__ == mod.__name__ and not name.startswith("_"):
                out.add(f"{info.name.removeprefix('motorde.kernels.')}.{name}")
    return out


def test_every_compiled_function_has_a_row_or_is_a_part():
    rows = {t.kernel for t in TWINS}
    missing = _compiled_functions() - rows - set(PARTS)
    assert not missing, f"compiled functions without a row in kernels/twins.py: {sorted(missing)}"


def test_rows_and_parts_name_compiled_functions():
    compiled = _compiled_functions()
    rows = [t.kernel for t in TWINS]
    assert len(rows) == len(set(rows)), "a kernel has two rows"
    assert not set(rows) & set(PARTS), "a kernel is both a row and a part"
    assert set(rows) <= compiled, sorted(set(rows) - compiled)
    assert set(PARTS) <= compiled, sorted(set(PARTS) - compiled)
    assert set(PARTS.values()) <= set(rows), sorted(set(PARTS.values()) - set(rows))


@pytest.mark.parametrize("twin", TWINS, ids=lambda t: t.kernel)
def test_the_reference_exists(twin):
    assert callable(_resolve(twin.reference)), twin.reference


def _test_functions(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding="utf-8"))
    return {n.name for n in tree.body if isinstance(n, ast.FunctionDef) and n.name.startswith("test_")}


@pytest.mark.parametrize("twin", TWINS, ids=lambda t: t.kernel)
def test_the_row_has_a_test(twin):
    path, _, func = twin.test.partition("::")
    assert (ROOT / path).is_file(), f"{twin.kernel}: no test file {path}"
    assert func in _test_functions(ROOT / path), f"{twin.kernel}: no test {twin.test}"
