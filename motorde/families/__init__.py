"""Registry of experiment families.

A family module provides:
  SCHEMA                         family-specific config sections (see :mod:`schema`);
  resolve_algorithms(entries)    validate the ``algorithms:`` list, fill defaults;
  check(cfg)                     cross-field checks (raise ConfigError);
  deterministic(cfg, algorithm)  True if a run does not depend on its seed (one run only);
  execute(cfg, algorithm, variant, seed) -> (row: dict, arrays: dict[str, ndarray])
and may provide ``LATE_OPTIONS`` (see ``config.hashed_settings``), ``algorithm_names()`` (what
`motorde list` shows), ``METRICS`` (the row columns its report summarises, lower is better
unless named in ``HIGHER_IS_BETTER``) and ``ARRAYS`` ({npz key: what it holds}, plotted by
`motorde plot`). A plugin adds one with :func:`register_family` (docs/plugins.md).

The built-in families are imported on first use so that `motorde validate` stays fast.
"""
from __future__ import annotations

import importlib
from types import ModuleType

from motorde.core import plugins
from motorde.core.errors import UserError

FAMILY_MODULES: plugins.Registry = plugins.Registry("family", {
    "dc_motor": "motorde.families.dc_motor.family",
    "benchmarks": "motorde.families.benchmarks.family",
    "cvt": "motorde.families.cvt.family",
    "online": "motorde.families.online.family",
})

REQUIRED = ("SCHEMA", "resolve_algorithms", "check", "deterministic", "execute")


def family_names() -> tuple[str, ...]:
    """Every family: the built-in ones and those of the installed plugins."""
    plugins.load_entry_points()
    return tuple(FAMILY_MODULES)


def get_family(name: str) -> ModuleType:
    if name not in FAMILY_MODULES:
        plugins.load_entry_points()
    value = FAMILY_MODULES[name]
    return value if isinstance(value, ModuleType) else importlib.import_module(value)


def contract_problems(module: ModuleType) -> list[str]:
    """What ``module`` lacks to be a family (empty when it is one)."""
    out = [f"no {a}" for a in REQUIRED if not hasattr(module, a)]
    out += [f"{a} is not callable" for a in REQUIRED[1:] if hasattr(module, a) and not callable(getattr(module, a))]
    if hasattr(module, "SCHEMA") and not isinstance(module.SCHEMA, dict):
        out.append("SCHEMA is not a mapping of config sections")
    return out


def register_family(name: str, module: ModuleType | str) -> None:
    """Add family ``name``, a module (or its dotted name) with the attributes listed above.

    UserError (one line, naming the plugin being imported) if the name is taken or the module
    breaks the contract."""
    mod = importlib.import_module(module) if isinstance(module, str) else module
    bad = contract_problems(mod)
    if bad:
        raise UserError(f"family {name!r} ({getattr(mod, '__name__', mod)}): not a family: " + "; ".join(bad)
                        + " (docs/plugins.md, 'A family')")
    FAMILY_MODULES.register(name, mod)
