"""A bad study file fails before anything runs, naming the field (factors, design, experiments)."""
from __future__ import annotations

import pytest
import yaml

from motorde.core.errors import ConfigError
from motorde_cli.readings_cmd import run_study
from reliability_helpers import tiny_study

CASES = {
    "three levels": (lambda r: r["factors"][0].update(levels=["pareto", "j1", "x"]), "factors[0].levels"),
    "equal levels": (lambda r: r["factors"][0].update(levels=["j1", "j1"]), "factors[0].levels"),
    "unknown experiment": (lambda r: r["factors"][0].update(experiments=["exp9"]), "factors[0].experiments"),
    "bad level value": (lambda r: r["factors"][0].update(levels=["pareto", "best"]), "optimiser.survival"),
    "unknown key": (lambda r: r["factors"][1].update(key="filter.knd"), "factors[1].key"),
    "unknown key for the listed experiments": (lambda r: r["factors"][1].update(key="filter.knd",
                                                                                 experiments=["exp1"]), "filter"),
    "duplicate name": (lambda r: r["factors"][1].update(name=r["factors"][0]["name"]), "factors"),
    "follow-up too large": (lambda r: r["followup"].update(factors=9), "followup.factors"),
    "bad design": (lambda r: r["screening"].update(design="latin"), "screening.design"),
    "fractional without generators": (lambda r: r["screening"].update(design="fractional_factorial"),
                                      "screening.generators"),
    "missing config": (lambda r: r["experiments"].update(exp1="nope.yaml"), "experiments.exp1"),
    "zero seeds": (lambda r: r.update(seeds=0), "seeds"),
    "unknown top-level key": (lambda r: r.update(sedes=5), "sedes"),
    "section not a mapping": (lambda r: r.update(followup=[4]), "followup"),
    "unknown section key": (lambda r: r["followup"].update(factor=4), "followup.factor"),
    "factors of two families": (lambda r: r["factors"][0].update(experiments=["exp1", "cvt"]), "factors[0].experiments"),
}


@pytest.mark.parametrize("case", list(CASES))
def test_bad_study_names_the_field_and_writes_nothing(tmp_path, case):
    change, field = CASES[case]
    path = tiny_study(tmp_path, cvt_factors=["cvt_scaling"])
    raw = yaml.safe_load(path.read_text())
    change(raw)
    path.write_text(yaml.safe_dump(raw))
    with pytest.raises(ConfigError) as exc:
        run_study(path, jobs=1, say=lambda m: None)
    assert field in exc.value.path
    assert not (tmp_path / "readings").exists()
