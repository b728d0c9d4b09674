"""`--variant` runs exactly what it names: a DE variant, or an algorithm with its one variant (pso,
nsga2); the oracle only when named; no filter runs everything."""
from pathlib import Path

import pytest

from motorde.core.errors import UserError
from motorde.runner.runner import plan

CONFIGS = Path(__file__).resolve().parents[2] / "configs"


def _runs(config, variants):
    ((_, specs),) = plan(CONFIGS / config, variants=variants)
    return sorted({(s.algorithm["name"], s.variant["name"]) for s in specs})


def test_single_variant_algorithms_are_filtered():
    assert _runs("exp4.yaml", ["pso"]) == [("pso", "pso")]
    assert _runs("exp4.yaml", ["nsga2", "pso"]) == [("nsga2", "nsga2"), ("pso", "pso")]


def test_the_oracle_runs_only_when_named_or_unfiltered():
    assert _runs("exp1.yaml", ["current-to-rand/1"]) == [("mde", "current-to-rand/1")]
    assert _runs("exp1.yaml", ["current-to-rand/1", "oracle"]) == [("mde", "current-to-rand/1"), ("oracle", "oracle")]
    everything = _runs("exp1.yaml", None)
    assert ("oracle", "oracle") in everything and ("nominal", "nominal") in everything and len(everything) == 11


def test_an_algorithm_name_selects_all_its_variants_and_unknown_names_fail():
    assert len(_runs("exp1.yaml", ["mde"])) == 9
    with pytest.raises(UserError, match="--variant: 'sade' is not in this config"):
        _runs("exp1.yaml", ["sade"])
