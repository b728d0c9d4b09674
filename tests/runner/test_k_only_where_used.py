"""A K on a DE variant without K (DC eq. 26: only current-to-* have one) is a config error; a K sweep
sets K only on the variants that use it."""
import pytest

from motorde.core.errors import ConfigError
from motorde.runner.config import resolve_config, resolve_points


def _cfg(variants, **extra):
    return {"experiment": "k", "algorithms": [{"name": "mde", "variants": variants}], **extra}


def test_k_on_a_variant_without_k_is_rejected():
    with pytest.raises(ConfigError, match=r"algorithms\[0\]\.variants\[1\].*no K for this variant"):
        resolve_config(_cfg([{"name": "current-to-rand/1", "F": 0.5, "K": 0.4}, {"name": "rand/1/bin", "F": 0.5, "K": 0.4}]))


def test_k_where_it_belongs_is_kept():
    cfg = resolve_config(_cfg([{"name": "current-to-rand/1", "F": 0.5, "K": 0.3}, {"name": "rand/1/bin", "F": 0.5}]))
    assert [v["K"] for v in cfg["algorithms"][0]["variants"]] == [0.3, 0.0]


def test_a_k_sweep_touches_only_variants_with_k():
    _, points = resolve_points(_cfg([{"name": "current-to-rand/1", "F": 0.5, "K": 0.4}, {"name": "rand/1/bin", "F": 0.5}],
                                    sweep={"K": [0.2, 0.6]}))
    assert [[v["K"] for v in p.cfg["algorithms"][0]["variants"]] for p in points] == [[0.2, 0.0], [0.6, 0.0]]
    with pytest.raises(ConfigError, match="that have a K"):
        resolve_points(_cfg([{"name": "rand/1/bin", "F": 0.5}], sweep={"K": [0.2]}))
