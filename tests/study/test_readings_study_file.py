"""A bad study file fails before anything runs, naming the field (factors, design, experiments)."""
from __future__ import annotations

import pytest
import yaml

from motorde.core.errors import ConfigError
from motorde_cli.readings_cmd import run_study
from tests.helpers import tiny_study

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
    "two factors of a block on one key": (lambda r: r["factors"][1].update(key="optimiser.survival", levels=["pareto", "j1"],
                                                                          experiments=["exp1"]), "factors[1].key"),
    "a block named after another family": (lambda r: r["factors"][0].update(block="cvt"), "factors[0].block"),
    "labels not one per level": (lambda r: r["factors"][0].update(labels=["only_one"]), "factors[0].labels"),
    # the protocol (docs/readings.md, "The protocol")
    "no protocol": (lambda r: r.pop("protocol"), "protocol"),
    "a response fitted and held out": (lambda r: r["protocol"]["holdout"].append("fit_loss"), "protocol.holdout"),
    "an unknown response": (lambda r: r["protocol"]["holdout"].append("hold_t9_agree"), "protocol.holdout"),
    "a fitted table held out": (lambda r: r["protocol"]["holdout"].append("exp1_within"), "protocol.holdout"),
    "a mixed response fitted": (lambda r: r["protocol"].update(fit=["fit_loss", "fid_log_mean"]), "protocol.fit"),
    "a fit without fit_loss": (lambda r: r["protocol"].update(fit=["exp1_within"]), "protocol.fit"),
    "a fitted block ranked as exploratory": (lambda r: r["protocol"]["exploratory"].update(dc_motor=["stat_C1"]),
                                             "protocol.exploratory.dc_motor"),
    "an exploratory block without its ranking": (lambda r: r["protocol"]["exploratory"].pop("cvt"),
                                                 "protocol.exploratory"),
    "an exploratory ranking on a verdict": (lambda r: r["protocol"]["exploratory"].update(cvt=["verdict_D1"]),
                                            "protocol.exploratory.cvt"),
    "nearly implied but not held out": (lambda r: r["protocol"].update(nearly_implied=["fit_loss"]),
                                        "protocol.nearly_implied"),
    "a tie rule not the protocol's": (lambda r: r["protocol"]["ties"].update(fit="last_point"), "protocol.ties.fit"),
    # two factors on one key of one experiment are confounded (they used to be accepted)
    "two factors on one key": (lambda r: r["factors"].append({**r["factors"][0], "name": "again",
                                                              "levels": r["factors"][0]["levels"][::-1]}),
                               "factors[3]"),
    # the fitted overlay is written to fit.reading: never one of the study's own inputs
    "fit.reading is the study file": (lambda r: r["fit"].update(reading="study.yaml"), "fit.reading"),
    "fit.reading is an experiment's config": (lambda r: r["fit"].update(reading="exp1.yaml"), "fit.reading"),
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
