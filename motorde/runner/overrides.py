"""Composing a config before it is resolved: ``base:`` inheritance, reading overlays, ``--set``.

Precedence, lowest first (each layer deep-merges over the one before):

  1. the ``base:`` chain, the farthest ancestor first (``base`` is a path relative to the folder
     of the file that names it; chains are allowed, a cycle is an error);
  2. the config file itself;
  3. reading overlays (``--reading NAME``: ``configs/readings/NAME.yaml``), in the order given;
  4. ``--set dotted.key=value`` items, in the order given (the value is parsed as YAML).

Deep merge: a mapping merges key by key into the mapping below it; anything else (a list, a
scalar, ``null``) replaces what was there, so ``algorithms:`` and ``sweep`` values are replaced
whole. The result is a plain raw config: :func:`motorde.runner.config.resolve_points`
validates it like any file, and the run key hashes the resolved values, so an overridden key
changes the run key exactly when its value differs from what the file gave.
"""
from __future__ import annotations

import copy
import re
from pathlib import Path
from typing import Any

from motorde.core.errors import ConfigError, UserError
from motorde.core.loading import MAX_SET_BYTES, is_dir, is_regular_file, load_yaml_file, parse_yaml
from motorde.runner.config import _set_path, load_yaml
from motorde.runner.kind import config_kind

# ``--set`` keys: dotted names with optional list indices, e.g. algorithms[0].variants[2].F
_SET_KEY = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*(\[\d+\])*(\.[A-Za-z_][A-Za-z0-9_]*(\[\d+\])*)*$")
# Keys an overlay or --set may not give: they choose the files being composed, not values.
_COMPOSITION_KEYS = ("base",)
READINGS_DIR = Path("configs") / "readings"


def deep_merge(lower: dict, upper: dict) -> dict:
    """``upper`` over ``lower``: mappings merge recursively, other values replace (inputs untouched)."""
    out = copy.deepcopy(lower)
    for key, value in upper.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = deep_merge(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


MAX_BASE_CHAIN = 16  # bases above a config (shipped configs use one); a longer chain is a mistake


def load_with_base(path: str | Path, _chain: tuple[Path, ...] = (), files: list[Path] | None = None) -> dict:
    """The raw config of ``path`` with its ``base:`` chain merged underneath (``base`` removed).

    The chain is followed without recursion: at most ``MAX_BASE_CHAIN`` bases, and a cycle or a
    chain too long is named whole in one line. ``files``, when given, receives every file read."""
    here = Path(path)
    layers: list[dict] = []
    names: list[Path] = []   # the files of the chain, this one first
    seen: list[Path] = list(_chain)
    while True:
        raw = load_yaml(here)  # first: it names an unreadable file (symlink loop, mode 000) in one line
        _plugin_files_beside(raw, here)
        key = _resolved(here)
        if key in seen:
            loop = " -> ".join(p.name for p in (*seen[seen.index(key):], key))
            raise UserError(f"config {names[0] if names else here}: base: cycle {loop}; allowed: a chain of bases "
                            "that ends")
        seen.append(key)
        names.append(here)
        if files is not None:
            files.append(here)
        if "base" not in raw:
            layers.append(raw)
            break
        base = raw.pop("base")
        layers.append(raw)
        if not isinstance(base, str) or not base.strip():
            raise ConfigError(f"{here}: base", base, "a path to another YAML config, relative to this file's folder")
        if len(names) > MAX_BASE_CHAIN:
            shown = [p.name for p in names[:3]] + ["..."] + [p.name for p in names[-2:]] + [base]
            raise UserError(f"{names[0]}: base: a chain of more than {MAX_BASE_CHAIN} bases ({' -> '.join(shown)}) "
                            f"is not valid; allowed: at most {MAX_BASE_CHAIN} bases above a config")
        target = Path(base) if Path(base).is_absolute() else here.parent / base
        if not is_regular_file(target):
            raise ConfigError(f"{here}: base", base, f"an existing YAML file (looked for {target})")
        here = target
    out = layers.pop()
    while layers:
        out = deep_merge(out, layers.pop())
    return out


def _resolved(path: Path) -> Path:
    try:
        return path.resolve()
    except (OSError, RuntimeError):  # a loop or an over-long name: the loader has named it already
        return path.absolute()


def _plugin_files_beside(raw: dict, here: Path) -> None:
    """A ``plugins:`` entry that is a relative ``.py`` path is relative to the config's folder (as
    ``base:`` is), wherever the command runs from; module names are left as they are."""
    listed = raw.get("plugins")
    if isinstance(listed, list):
        raw["plugins"] = [str(here.parent / s) if isinstance(s, str) and s.endswith(".py") and not Path(s).is_absolute()
                          else s for s in listed]


def reading_names(root: Path | None = None) -> list[str]:
    """Names of the reading overlays in ``configs/readings/`` (sorted). Other YAML files there
    (the reading study's ``study.yaml``, which has a top-level ``study:`` key) are not overlays,
    and neither is anything that is not a regular file (a FIFO there must not block)."""
    folder = _readings_dir(root)
    if not folder:
        return []
    return sorted(p.stem for p in folder.glob("*.yaml") if is_regular_file(p) and not _is_study(p))


def _is_study(path: Path) -> bool:
    try:
        raw = load_yaml_file(path)
    except UserError:
        return False
    return config_kind(raw) == "study"


def _readings_dir(root: Path | None = None) -> Path | None:
    """configs/readings/ under ``root``, the working directory, or the source checkout."""
    candidates = [root] if root is not None else [Path.cwd(), Path(__file__).resolve().parents[2]]
    for base in candidates:
        folder = base / READINGS_DIR
        if is_dir(folder):
            return folder
    return None


def load_reading(name: str, root: Path | None = None) -> tuple[str, dict]:
    """(name, option values) of a reading overlay, given by name or by path.

    An overlay is a YAML mapping of config keys plus a ``reading:`` block (name, family, about)
    that documents it and is dropped here. It may not name a ``base``.
    """
    reading, values, _ = load_reading_family(name, root)
    return reading, values


def load_reading_family(name: str, root: Path | None = None) -> tuple[str, dict, str]:
    """(name, option values, family) of a reading overlay (see :func:`load_reading`); the family
    is one of the known families (ConfigError otherwise)."""
    from motorde.families import FAMILY_MODULES

    if not isinstance(name, str) or not name:
        raise ConfigError("--reading", name, "a reading name (configs/readings/NAME.yaml) or a path")
    p = Path(name)
    if not (p.suffix in (".yaml", ".yml") and is_regular_file(p)):
        folder = _readings_dir(root)
        p = folder / f"{name}.yaml" if folder else p
        if not is_regular_file(p):
            names = reading_names(root)
            raise ConfigError("--reading", name, "one of " + ", ".join(names) if names
                              else "a reading overlay file (none found under configs/readings/)")
    raw = load_yaml(p)
    meta = raw.pop("reading", None)
    if not isinstance(meta, dict) or not all(isinstance(meta.get(k), str) for k in ("name", "family", "about")):
        raise ConfigError(f"{p}: reading", meta, "a mapping with name, family and about (every overlay documents itself)")
    if meta["family"] not in FAMILY_MODULES:
        raise ConfigError(f"{p}: reading.family", meta["family"], "one of " + ", ".join(FAMILY_MODULES))
    for key in _COMPOSITION_KEYS:
        if key in raw:
            raise ConfigError(f"{p}: {key}", raw[key], "no base in an overlay (an overlay applies to any config)")
    return meta["name"], raw, meta["family"]


def parse_set(item: Any) -> tuple[str, Any]:
    """``dotted.key=value`` -> (key, YAML-parsed value). Raises ConfigError naming ``--set``."""
    if not isinstance(item, str) or "=" not in item:
        raise ConfigError("--set", item, "dotted.key=value, e.g. optimiser.survival=j1")
    key, text = item.split("=", 1)
    key = key.strip()
    if not _SET_KEY.match(key):
        raise ConfigError("--set", item, "dotted.key=value with a key such as optimiser.CR or "
                          "algorithms[0].variants[1].F")
    if key.split(".")[0].split("[")[0] in _COMPOSITION_KEYS:
        raise ConfigError(f"--set {key}", text, "no base here (name the base in the config file)")
    if len(text.encode()) > MAX_SET_BYTES:
        raise ConfigError(f"--set {key}", text, f"a value of at most {MAX_SET_BYTES} bytes")
    try:
        # the configs' own loader (depth, alias and size limits; YAML 1.2 floats such as 5e-2 at any depth)
        value = parse_yaml(text, key, "--set") if text.strip() else None
    except UserError as exc:
        why = str(exc).split(": ", 1)[1] if ": " in str(exc) else str(exc)
        if why.startswith("not valid YAML"):
            raise ConfigError(f"--set {key}", text, "a YAML value such as 0.5, j1, true or [0.8, 0.2]") from None
        raise ConfigError(f"--set {key}", text, f"a YAML value within the loader's limits ({why})") from None
    return key, value


def apply_sets(raw: dict, items: list[str]) -> tuple[dict, list[str]]:
    """``raw`` with every ``--set`` item put in place (later items win); also the keys set."""
    out = copy.deepcopy(raw)
    keys = []
    for item in items:
        key, value = parse_set(item)
        _set_path(out, key, value, f"--set {key}")
        keys.append(key)
    return out, keys


def compose(config: dict | str | Path, readings: list[str] | None = None,
            sets: list[str] | None = None) -> tuple[dict, list[str]]:
    """The raw config to resolve: file (with its base chain) < reading overlays < ``--set``.

    Returns it with the keys given by ``--set`` (so errors about them can name ``--set``).
    A mapping ``config`` may name a ``base`` relative to the working directory.
    """
    if isinstance(config, (str, Path)):
        raw = load_with_base(config)
    else:
        raw = dict(config)
        if "base" in raw:
            base = raw.pop("base")
            if not isinstance(base, (str, Path)) or not str(base).strip():
                raise ConfigError("base", base, "a path to another YAML config")
            raw = deep_merge(load_with_base(base), raw)
    for name in readings or []:
        reading, values, family = load_reading_family(name)
        mine = raw.get("family", "dc_motor")
        if family != mine:
            # an overlay's keys are those of its family: on another family they would be unknown
            # keys at best and a silently different experiment at worst
            raise ConfigError(f"--reading {name}", f"reading.family {family}", f"an overlay whose reading.family "
                              f"is {mine}, this config's family")
        raw = deep_merge(raw, values)
    return apply_sets(raw, list(sets or []))


def blame_set(exc: ConfigError, keys: list[str]) -> ConfigError:
    """An error about a key given by ``--set`` is reported as ``--set <key>``."""
    for key in keys:
        if exc.path == key or exc.path.startswith(key + ".") or exc.path.startswith(key + "["):
            return ConfigError(f"--set {exc.path}", exc.value, exc.allowed)
    return exc
