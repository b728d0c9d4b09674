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
    """(key, default as written in YAML-ish Python repr, meaning) for ``family``'s schema, then every
    algorithm's own keys under ``algorithms:`` (``algorithms[NAME]...``)."""
    from motorde.runner.config import common_schema
    from motorde.families import FAMILY_MODULES, get_family
    from motorde.core.schema import describe

    return describe({**common_schema(tuple(FAMILY_MODULES)), **get_family(family).SCHEMA}) + algorithm_rows(family)


# what an algorithm entry takes besides its schema'd params (the DE variants, the CVT protocols)
_BASELINE_DOC = {"oracle": "The controller given the true p(t): a reference, not a bound. No parameters; "
                           "deterministic (one run) without measurement noise.",
                 "nominal": "The controller with Table 1's nominal parameters, never tuned: the bar to beat. No "
                            "parameters; deterministic (one run) without measurement noise."}


def algorithm_rows(family: str) -> list[tuple[str, str, str]]:
    """The keys of each algorithm entry of ``family``: the DE variants (name, F, K) of mde, the
    params of every registered optimiser (NSGA-II, PSO), the goal attainment's protocols."""
    from motorde.core.schema import describe
    from motorde.families import get_family
    from motorde.optimisers import registry
    from motorde.optimisers.de_variants import VARIANTS

    mod = get_family(family)
    names = mod.algorithm_names() if hasattr(mod, "algorithm_names") else tuple(getattr(mod, "ALGORITHMS", ()))
    rows = []
    for name in names:
        if name == "mde" and family != "cvt":
            rows += [("algorithms[mde].variants[].name", "(required)", "A DE variant (eq. 26). Allowed: "
                      + ", ".join(VARIANTS) + "."),
                     ("algorithms[mde].variants[].F", "(required)", "Scale factor F of the variant's difference "
                      "vectors (eq. 26)."),
                     ("algorithms[mde].variants[].K", "0.0", "Combination factor K of the current-to-* variants "
                      "(eq. 26); a K on another variant is a config error.")]
        elif name == "mde":
            rows.append(("algorithms[mde]", "-", "The multi-objective DE on the CVT problem (rand/1/bin); its "
                         "settings are under optimiser:."))
        elif name in registry.ONLINE_OPTIMISERS:
            rows += describe(registry.ONLINE_OPTIMISERS[name].params_schema, f"algorithms[{name}].params")
        elif name in _BASELINE_DOC:
            rows.append((f"algorithms[{name}]", "-", _BASELINE_DOC[name]))
        elif name == "goal_attainment":
            from motorde.families.cvt.family import PROTOCOLS

            rows += [("algorithms[goal_attainment].protocols", "['table_II']", "Start protocols to run. Allowed: "
                      + ", ".join(PROTOCOLS) + "."),
                     ("algorithms[goal_attainment].n_random", "10", "Number of random starts of the random "
                      "protocol (1-10000).")]
    return rows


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
