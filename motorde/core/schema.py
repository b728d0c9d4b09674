"""A small declarative schema for YAML experiment configs.

Each family (DC motor, CVT, benchmarks) declares its keys as :class:`Field` objects in a
nested dict.  :func:`resolve` checks a user config against it (unknown keys with the nearest
valid key suggested, types, choices, ranges) and fills in defaults, so that every
ambiguity of the papers is a named key with a documented default.
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass
from typing import Any, Callable, Mapping

from motorde.core.errors import ConfigError

_TYPE_NAMES = {int: "an integer", float: "a number", bool: "true/false", str: "a string",
               list: "a list", dict: "a mapping"}


@dataclass(frozen=True)
class Field:
    """One config key.

    kind: python type (int, float, bool, str, list, dict); ``float`` accepts ints.
    default: value used when the key is absent (``REQUIRED`` makes it mandatory).
    choices: allowed values for strings.
    low/high: inclusive range for numbers (``low_open``/``high_open`` make it exclusive).
    item: Field for list items; length: exact list length.
    nullable: ``null`` allowed.
    doc: what the key means, and the paper's symbol / reading note.
    """

    kind: type
    default: Any
    doc: str = ""
    choices: tuple | None = None
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    item: "Field | None" = None
    length: int | None = None
    nullable: bool = False
    check: Callable[[Any], str | None] | None = None


REQUIRED = object()
Schema = Mapping[str, "Field | Schema"]


def _type_ok(kind: type, value: Any) -> bool:
    if kind is float:
        return isinstance(value, (int, float)) and not isinstance(value, bool)
    if kind is int:
        return isinstance(value, int) and not isinstance(value, bool)
    return isinstance(value, kind)


def check_value(field: Field, value: Any, path: str) -> Any:
    if value is None:
        if field.nullable:
            return None
        raise ConfigError(path, value, _TYPE_NAMES.get(field.kind, field.kind.__name__))
    if not _type_ok(field.kind, value):
        allowed = _TYPE_NAMES.get(field.kind, field.kind.__name__)
        if field.choices:
            allowed = "one of " + ", ".join(map(str, field.choices))
        raise ConfigError(path, value, allowed)
    if field.kind is float:
        try:
            value = float(value)
        except OverflowError:  # an integer beyond the float range
            raise ConfigError(path, value, "a finite number") from None
        if not math.isfinite(value):
            raise ConfigError(path, value, "a finite number")
    if field.choices is not None and value not in field.choices:
        raise ConfigError(path, value, "one of " + ", ".join(map(str, field.choices)))
    if field.kind in (int, float):
        lo_bad = field.low is not None and (value < field.low or (field.low_open and value == field.low))
        hi_bad = field.high is not None and (value > field.high or (field.high_open and value == field.high))
        if lo_bad or hi_bad:
            lo = "-inf" if field.low is None else f"{field.low:g}"
            hi = "inf" if field.high is None else f"{field.high:g}"
            lb = "(" if field.low_open or field.low is None else "["
            rb = ")" if field.high_open or field.high is None else "]"
            raise ConfigError(path, value, f"a value in {lb}{lo}, {hi}{rb}")
    if field.kind is list:
        if field.length is not None and len(value) != field.length:
            raise ConfigError(path, value, f"a list of exactly {field.length} items")
        if field.item is not None:
            value = [check_value(field.item, v, f"{path}[{i}]") for i, v in enumerate(value)]
    if field.check is not None:
        problem = field.check(value)
        if problem:
            raise ConfigError(path, value, problem)
    return value


def resolve(schema: Schema, given: Any, path: str = "") -> dict:
    """Validate ``given`` against ``schema`` and return it with every default filled in."""
    if given is None:
        given = {}
    if not isinstance(given, Mapping):
        raise ConfigError(path or "<config>", given, "a mapping of keys")
    out: dict = {}
    for key in given:
        if not isinstance(key, str) or key not in schema:
            near = difflib.get_close_matches(str(key), list(schema), n=1, cutoff=0.5)
            hint = f"did you mean '{near[0]}'? " if near else ""
            full = f"{path}.{key}" if path else str(key)
            raise ConfigError(full, "(unknown key)", hint + "valid keys: " + ", ".join(sorted(schema)))
    for key, spec in schema.items():
        full = f"{path}.{key}" if path else key
        if isinstance(spec, Field):
            if key in given:
                out[key] = check_value(spec, given[key], full)
            elif spec.default is REQUIRED:
                raise ConfigError(full, "(missing)", "this key is required")
            else:
                out[key] = spec.default
        else:
            out[key] = resolve(spec, given.get(key), full)
    return out


def describe(schema: Schema, prefix: str = "") -> list[tuple[str, str, str]]:
    """Flatten a schema to (path, default, doc) rows, for docs and `motorde options`."""
    rows = []
    for key, spec in schema.items():
        full = f"{prefix}.{key}" if prefix else key
        if isinstance(spec, Field):
            default = "(required)" if spec.default is REQUIRED else repr(spec.default)
            doc = spec.doc
            if spec.choices:
                doc += " Allowed: " + ", ".join(map(str, spec.choices)) + "."
            rows.append((full, default, doc))
        else:
            rows.extend(describe(spec, full))
    return rows


def algorithm_entries(entries: list, names: tuple[str, ...] | list[str],
                      allowed_keys: Callable[[str], set[str]]) -> list[tuple[str, str, dict]]:
    """The checks every family's ``algorithms:`` list shares.

    A non-empty list whose items are mappings with a known ``name`` (a bare string is read as a
    name) and only the keys ``allowed_keys(name)`` allows. Returns (path, name, entry) triples
    for the family to resolve further.
    """
    if not isinstance(entries, list) or not entries:
        raise ConfigError("algorithms", entries, "a non-empty list of {name: " + "|".join(names) + ", ...}")
    out = []
    for i, entry in enumerate(entries):
        path = f"algorithms[{i}]"
        if isinstance(entry, str):
            entry = {"name": entry}
        if not isinstance(entry, dict):
            raise ConfigError(path, entry, "a mapping with key name")
        name = entry.get("name")
        if name not in names:
            raise ConfigError(f"{path}.name", name, "one of " + ", ".join(names))
        allowed = allowed_keys(name)
        unknown = set(entry) - allowed
        if unknown:
            raise ConfigError(f"{path}.{sorted(map(str, unknown))[0]}", "(unknown key)",
                              "valid keys: " + ", ".join(sorted(allowed)))
        out.append((path, name, entry))
    return out
