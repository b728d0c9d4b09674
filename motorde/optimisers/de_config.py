"""The DE part of a family's config, shared by every family that runs MDE (DC motor, benchmarks, CVT).

``variants`` entries (DC eq. 26: a variant name, F, and K for the current-to-* mutations), the
L_p weights of eq. 27, and the :class:`~motorde.optimisers.mde.DESettings` of one variant built
from a resolved config's ``optimiser`` and ``decision`` blocks.
"""
from __future__ import annotations

from motorde.core.errors import ConfigError
from motorde.core.schema import Field
from motorde.optimisers.de_variants import DIR_ORDERS, INDEX_SAMPLERS, VARIANTS
from motorde.optimisers.mde import DESettings


def lp_weights_field(doc: str, default=(0.8, 0.2)) -> Field:
    """L_p weights (w1, w2) of eq. 27: non-negative and not both zero (all-zero weights rank every
    candidate alike, so the choice would silently become the first non-dominated member)."""
    return Field(list, list(default), doc, item=Field(float, 0.0, low=0.0), length=2,
                 check=lambda w: None if sum(w) > 0 else "two weights >= 0, not both 0")


def _variant_entry_problem(v) -> tuple[str, object, str] | None:
    """(sub-path, value, what is allowed) of the first problem of one ``variants`` entry, or None."""
    if not isinstance(v, dict):
        return "", v, "a mapping with keys name, F, K"
    unknown = set(v) - {"name", "F", "K"}
    if unknown:
        first = sorted(map(str, unknown))[0]
        return f".{first}", "(unknown key)", "variant keys name, F, K"
    if not isinstance(v.get("name"), str) or v.get("name") not in VARIANTS:
        return ".name", v.get("name"), "one of " + ", ".join(VARIANTS)
    # DC eq. 26: only the current-to-* mutations have a K. K = 0 is "no K": the resolved config
    # writes it for every variant (the run key hashes it), so a resolved config reads back.
    if v.get("K", 0.0) != 0.0 and not VARIANTS[v["name"]].uses_K:
        return ".K", v["K"], "no K for this variant (K belongs to " + ", ".join(n for n, d in VARIANTS.items() if d.uses_K) + ")"
    for key in ("F", "K"):
        if key == "F" and key not in v:
            return ".F", "(missing)", "F, a number in (0, 2]"
        val = v.get(key, 0.0)
        ok = isinstance(val, (int, float)) and not isinstance(val, bool) and (0.0 < val <= 2.0 or (key == "K" and val == 0.0))
        if not ok:
            return f".{key}", val, "a number in (0, 2]" if key == "F" else "a number in [0, 2]"
    return None


def resolve_de_variants(variants, path: str) -> list[dict]:
    """Validate an ``mde`` entry's ``variants`` list; -> [{name, F, K}] (K = 0 when absent)."""
    if not isinstance(variants, list) or not variants:
        raise ConfigError(f"{path}.variants", variants, "a non-empty list of {name, F, K}")
    resolved = []
    for j, v in enumerate(variants):
        problem = _variant_entry_problem(v)
        if problem:
            sub, bad, allowed = problem
            raise ConfigError(f"{path}.variants[{j}]{sub}", bad, allowed)
        resolved.append({"name": v["name"], "F": float(v["F"]), "K": float(v.get("K", 0.0))})
    names = [v["name"] for v in resolved]
    if len(set(names)) != len(names):
        raise ConfigError(f"{path}.variants", names, "each variant at most once")
    return resolved


def de_settings(optimiser: dict, decision: dict, variant: str, F: float, K: float, **given) -> DESettings:
    """:class:`DESettings` of one DE variant from a resolved config's ``optimiser`` and ``decision``
    blocks; ``given`` sets what the family fixes or derives itself (``NP``, ``G_max``, ``survival``
    when its block has no such key)."""
    o = optimiser
    fields = {"CR": o["CR"], "ranking": o["ranking"], "lp_weights": tuple(decision["weights"]),
              "lp_eta": decision["eta"], "tie_rule": o["tie_rule"], "bounds_handling": o["bounds_handling"],
              "violation_measure": o["violation_measure"], "current_to_rand_bin_base": o["current_to_rand_bin_base"],
              # absent: a config resolved before the option existed (argsort, ranking were the only readings)
              "index_sampler": o.get("index_sampler", INDEX_SAMPLERS.argsort),
              "dir_order": o.get("dir_order", DIR_ORDERS.ranking)}
    fields.update({key: o[key] for key in ("NP", "G_max", "survival") if key in o})
    fields.update(given)
    return DESettings(variant=variant, F=float(F), K=float(K), **fields)
