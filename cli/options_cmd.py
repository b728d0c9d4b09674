"""`motorde options FAMILY [--format text|json|md]`: every config key with its default and meaning.

Printed as plain text (never rich markup), so values such as ``x0 = [0, 0, 0]`` keep their
brackets, and never cut: long keys and meanings wrap instead.
"""
from __future__ import annotations

import ast
import json
import shutil
import textwrap


def option_rows(family: str) -> list[tuple[str, str, str]]:
    """(key, default as written in YAML-ish Python repr, meaning) for ``family``'s schema."""
    from motorde.experiments.config import common_schema
    from motorde.experiments.families import FAMILY_MODULES, get_family
    from motorde.core.schema import describe

    return describe({**common_schema(tuple(FAMILY_MODULES)), **get_family(family).SCHEMA})


def _value(default: str):
    """The default as a JSON value where its repr is a Python literal, else the text."""
    if default == "(required)":
        return None
    try:
        return ast.literal_eval(default)
    except (ValueError, SyntaxError):
        return default


def render_options(family: str, fmt: str = "text", width: int | None = None) -> str:
    rows = option_rows(family)
    if fmt == "json":
        return json.dumps([{"key": k, "default": _value(d), "required": d == "(required)", "meaning": m}
                           for k, d, m in rows], indent=2, default=str)
    if fmt == "md":
        esc = lambda s: s.replace("|", "\\|")  # noqa: E731
        lines = ["| key | default | meaning |", "|---|---|---|"]
        lines += [f"| `{k}` | `{esc(d)}` | {esc(m)} |" for k, d, m in rows]
        return "\n".join(lines)
    width = width or max(60, shutil.get_terminal_size((100, 24)).columns)
    out = []
    for key, default, meaning in rows:
        out.append(f"{key} = {default}")
        out += textwrap.wrap(meaning, width=width, initial_indent="    ", subsequent_indent="    ") or ["    "]
    return "\n".join(out)
