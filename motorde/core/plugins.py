"""Plugins: modules that add families, plants, controllers, on-line optimisers, DE variants and
report sections to motorde (docs/plugins.md).

A plugin is a Python module that calls the ``register_*`` functions of :mod:`motorde.api` when
it is imported. It is found in one of two ways:

* an installed package declares an entry point in the group :data:`GROUP`; every process
  (the CLI, each loky or Dask worker) imports those on first use (:func:`load_entry_points`);
* a config's ``plugins: [module]`` or ``motorde --plugin module`` names a module (or a ``.py``
  file) to import; the resolved config keeps the names, so every worker imports them too.

This module only imports and keeps the books: which plugin is being imported (so a registry
can say who registered a name), who owns each registered name, each plugin's version. The
registries themselves live with what they register (families in experiments, optimisers in
optimisers/registry, report sections in analysis) and call :func:`claim` before adding a name.

A plugin that cannot be imported, or registers a name that is taken, raises
:class:`PluginError`: one line naming the plugin (the CLI prints it and exits 2).
"""
from __future__ import annotations

import contextlib
import hashlib
import importlib
import importlib.util
import sys
from pathlib import Path
from typing import Iterable, Iterator

from motorde.core.errors import UserError

GROUP = "motorde.plugins"
BUILTIN = "motorde"
# what a plugin may register: the registries that call :func:`claim`
KINDS = ("family", "plant", "controller", "optimiser", "variant", "section")


class PluginError(UserError):
    """A plugin could not be imported, or registered a name twice (one line, names the plugin)."""


_owners: dict[tuple[str, str], str] = {}    # (kind, name) -> plugin that registered it (or BUILTIN)
_versions: dict[str, str] = {}              # plugin (module name) -> version, once imported
_importing: list[str] = []                  # plugins being imported now (a plugin may import another)
_entry_points_loaded = False
_requested: list[str] = []                  # `motorde --plugin` (or api) for this process's configs


SESSION = "__main__"  # registrations made outside any plugin's import (a script, a notebook)


def current() -> str:
    """The plugin being imported now, else :data:`SESSION` (motorde's own entries are claimed
    with ``who=BUILTIN``)."""
    return _importing[-1] if _importing else SESSION


def claim(kind: str, name: str, who: str | None = None) -> None:
    """Record that :func:`current` registers ``name`` of ``kind``; PluginError if it is taken.

    Registering the very same name again from the same plugin (a module imported twice under
    two names would do that) is an error as well: a registry holds one object per name."""
    if kind not in KINDS:
        raise ValueError(f"unknown plugin kind {kind!r}; one of {', '.join(KINDS)}")
    if not isinstance(name, str) or not name or not name.isprintable():
        raise PluginError(f"plugin {who or current()}: a {kind} name must be a non-empty printable string, got {name!r}")
    who = who or current()
    held = _owners.get((kind, name))
    if held is not None:
        by = "motorde itself" if held == BUILTIN else f"plugin {held}"
        raise PluginError(f"plugin {who}: registers {kind} {name!r}, which {by} already registered")
    _owners[(kind, name)] = who


def owner(kind: str, name: str) -> str | None:
    """Who registered ``name`` of ``kind`` (a plugin's module name or :data:`BUILTIN`); None if nobody."""
    return _owners.get((kind, name))


def loaded() -> dict[str, str]:
    """{plugin: version} of every plugin imported in this process, in import order (and
    :data:`SESSION`, version "session", once something was registered outside a plugin)."""
    out = dict(_versions)
    if SESSION in _owners.values():
        out[SESSION] = "session"
    return out


def _version_of(module_name: str, dist_version: str | None) -> str:
    """A plugin's version: its distribution's, else its ``__version__``, else a hash of its
    source file (a single-file plugin has no other; an edit then changes its runs' keys)."""
    mod = sys.modules.get(module_name)
    if dist_version:
        return dist_version
    declared = getattr(mod, "__version__", None)
    if isinstance(declared, str) and declared:
        return declared
    path = getattr(mod, "__file__", None)
    if path and Path(path).is_file():
        return "sha256:" + hashlib.sha256(Path(path).read_bytes()).hexdigest()[:12]
    return "unknown"


def _first_line(exc: BaseException) -> str:
    text = str(exc).strip().splitlines()
    return f"{type(exc).__name__}: {text[0]}" if text else type(exc).__name__


@contextlib.contextmanager
def _importing_as(name: str) -> Iterator[None]:
    _importing.append(name)
    try:
        yield
    finally:
        _importing.pop()


def module_name(spec: str) -> str:
    """The module name a plugin spec stands for: ``pkg.mod`` as given, ``dir/my_opt.py`` -> ``my_opt``."""
    return Path(spec).stem if spec.endswith(".py") else spec


def _import(spec: str, dist_version: str | None = None, attr: str | None = None) -> str:
    name = module_name(spec)
    if name in _versions:
        return name
    if not name.isidentifier() and not all(p.isidentifier() for p in name.split(".")):
        raise PluginError(f"plugin {spec!r}: not a module name or a .py file")
    with _importing_as(name):
        try:
            path = Path(spec).resolve() if spec.endswith(".py") else None
            if path is not None and not path.is_file():
                # a worker elsewhere (Dask) has no such path: the client uploaded the file onto its path
                if importlib.util.find_spec(name) is None:
                    raise PluginError(f"plugin {spec}: file not found")
                path = None
            if path is not None:
                # the file's folder goes on sys.path, so workers (which import it by name) find it too
                folder = str(path.parent)
                if folder not in sys.path:
                    sys.path.insert(0, folder)
            elif "" not in sys.path and str(Path.cwd()) not in sys.path:
                sys.path.append(str(Path.cwd()))  # `--plugin my_module` finds a module beside the user, as python -m does
            module = importlib.import_module(name)
            if attr:
                hook = getattr(module, attr, None)
                if not callable(hook):
                    raise PluginError(f"plugin {name}: entry point names {attr!r}, which the module does not define")
                hook()
        except PluginError:
            raise
        except ModuleNotFoundError as exc:
            missing = exc.name or name
            what = "no such module" if missing == name else f"it needs module {missing!r}, which is not installed"
            raise PluginError(f"plugin {name}: cannot be imported ({what})") from None
        except UserError as exc:  # a registry refused what the plugin registered
            raise PluginError(f"plugin {name}: {exc}") from None
        except Exception as exc:  # noqa: BLE001 - any failure of third-party code is the plugin's
            tb = exc.__traceback__
            where = ""
            while tb is not None:  # the deepest frame in the plugin's own file says where
                if tb.tb_frame.f_globals.get("__name__", "").split(".")[0] == name.split(".")[0]:
                    where = f" at {Path(tb.tb_frame.f_code.co_filename).name}:{tb.tb_lineno}"
                tb = tb.tb_next
            raise PluginError(f"plugin {name}: import failed{where} ({_first_line(exc)})") from None
    _versions[name] = _version_of(name, dist_version)
    return name


def load(specs: Iterable[str]) -> list[str]:
    """Import the plugins ``specs`` (module names or ``.py`` paths), each once per process; returns
    their module names. PluginError (one line) if one fails or registers a name that is taken."""
    load_entry_points()
    return [_import(s) for s in specs]


def request(specs: Iterable[str]) -> list[str]:
    """Import ``specs`` now and add them to every config this process resolves (``motorde
    --plugin``), so that the workers of its batches import them too."""
    specs = list(specs)
    names = load(specs)
    _requested.extend(s for s in specs if s not in _requested)
    return names


def requested() -> list[str]:
    return list(_requested)


def reset_requested() -> None:
    _requested.clear()


def load_entry_points() -> None:
    """Import every installed plugin of the entry-point group :data:`GROUP`, once per process.

    An entry point's value is ``module`` or ``module:function``; the function (if named) is
    called after the import and does the registering."""
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    from importlib.metadata import entry_points

    for ep in sorted(entry_points(group=GROUP), key=lambda e: e.name):
        dist = getattr(ep, "dist", None)
        mod, _, attr = ep.value.partition(":")
        _import(mod.strip(), dist_version=dist.version if dist is not None else None, attr=attr.strip() or None)


def describe(names: Iterable[str]) -> str:
    """``name=version;...`` of the plugins ``names`` (sorted), the provenance column's text."""
    return ";".join(f"{n}={_versions.get(n, 'unknown')}" for n in sorted(set(names)))


def source_file(name: str) -> str | None:
    """The file of a single-module plugin that is not part of an installed distribution (what a
    Dask client uploads to its workers), None for a package or an installed module."""
    mod = sys.modules.get(name)
    path = getattr(mod, "__file__", None)
    if not path or Path(path).name == "__init__.py":
        return None
    try:
        from importlib.metadata import packages_distributions

        if name.split(".")[0] in packages_distributions():
            return None
    except Exception:  # noqa: BLE001 - metadata of a broken install: treat as a plain file
        pass
    return path


class Registry(dict):
    """A registry of one plugin kind: a dict whose :meth:`register` claims the name first.

    Built-in entries (given at construction) are owned by :data:`BUILTIN`. Plain item
    assignment still works (and claims nothing), for code and tests that patch a registry."""

    def __init__(self, kind: str, builtin: dict | None = None):
        super().__init__()
        self.kind = kind
        _registries.append(self)
        for name, value in (builtin or {}).items():
            self.register(name, value, builtin=True)

    def register(self, name: str, value, builtin: bool = False) -> None:
        """Add ``name``; PluginError if taken. ``builtin``: motorde's own entry (a registry module
        may first be imported while a plugin is importing, which must not own the built-ins)."""
        claim(self.kind, name, BUILTIN if builtin else None)
        self[name] = value

    def __delitem__(self, name: str) -> None:
        super().__delitem__(name)
        _owners.pop((self.kind, name), None)

    def owned_by(self, plugin: str) -> list[str]:
        return [n for n in self if _owners.get((self.kind, n)) == plugin]


_registries: list[Registry] = []


def forget(name: str) -> None:
    """Drop plugin ``name``: its registrations and its module, so that it can be imported
    afresh (tests, and a notebook reloading a plugin it is editing)."""
    _versions.pop(name, None)
    for reg in _registries:
        for entry in reg.owned_by(name):
            del reg[entry]
    for key in [k for k, v in _owners.items() if v == name]:
        del _owners[key]
    sys.modules.pop(name, None)
