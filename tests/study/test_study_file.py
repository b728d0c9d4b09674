"""``study.study_file``: a bad study file fails before anything runs, naming the field (factors, design,
experiments); and the factor scopes it declares: a factor left out of an experiment cannot change it."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from motorde.core.errors import ConfigError
from motorde.families import get_family
from motorde.runner.config import load_yaml
from motorde.study import design as readings, study_file
from motorde.study.pipeline import run_study
from tests.helpers import tiny_study

# every case runs its own small configs: no module-scoped fixture or state
pytestmark = pytest.mark.spread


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


# --- factor scopes ---
# The study's factor scopes: a factor left out of an experiment cannot change that experiment.
#
# configs/readings/study.yaml lists, per factor, the experiments it is put into; the others keep
# their config so their runs are shared across design points. That is only sound if the factor's
# alternative level gives bit-identical runs there, which this checks on a small run of every
# algorithm of each such experiment (and, as a control, that the check sees a change where the
# factor is listed).
ROOT = Path(__file__).resolve().parents[2]
STUDY = study_file.load_study(ROOT / "configs" / "readings" / "study.yaml")
SMALL = {"plant.t_final": 0.15, "optimiser.G_max": 3, "optimiser.engine": "numpy"}
VARIANT = "current-to-rand/1"
UNCOMPARED = ("wall_seconds",)

# within a family: another family's experiments do not have the factor's keys at all
FAMILY = {e: str(load_yaml(p).get("family", "dc_motor")) for e, p in STUDY.experiments.items()}
# Blocks whose factors go into their experiments by definition, not because they are inert
# elsewhere: the exp4 block reads what [31] and [32] leave open for Exp 4's NSGA-II and PSO; in
# Exp 1-3 the same keys define the experiment (memory.enabled) or are the DC block's own readings
# (decision_set, seed_fraction), and the algorithms[] params name NSGA-II's and PSO's entries.
BY_DEFINITION = {"exp4": ("exp4",)}
OMITTED = [(f.name, e) for f in STUDY.factors for e in STUDY.experiments
           if e not in f.experiments and FAMILY[e] == FAMILY[f.experiments[0]] and f.block not in BY_DEFINITION]


def test_a_block_by_definition_lists_exactly_its_experiments():
    for f in STUDY.factors:
        if f.block in BY_DEFINITION:
            assert f.experiments == BY_DEFINITION[f.block], f.name


def _runs(experiment: str, values: dict, **small) -> list:
    cfg = readings.experiment_config(STUDY, experiment, {**SMALL, **small, **values}, 1, Path("unused"))
    fam = get_family(cfg["family"])
    out = []
    for alg in cfg["algorithms"]:
        for var in alg["variants"]:
            if alg["name"] == "mde" and var["name"] != VARIANT:
                continue
            row, arrays = fam.execute(cfg, alg, var, 0)
            out.append(({k: v for k, v in row.items() if k not in UNCOMPARED}, arrays))
    return out


def _same(a: list, b: list) -> bool:
    if len(a) != len(b):
        return False
    for (ra, xa), (rb, xb) in zip(a, b):
        if ra.keys() != rb.keys() or any(not np.array_equal(ra[k], rb[k], equal_nan=True) for k in ra):
            return False
        if xa.keys() != xb.keys() or any(not np.array_equal(xa[k], xb[k], equal_nan=True) for k in xa):
            return False
    return True


def _factor(name: str) -> study_file.Factor:
    return next(f for f in STUDY.factors if f.name == name)


@pytest.mark.parametrize("factor,experiment", OMITTED, ids=[f"{f}-{e}" for f, e in OMITTED])
def test_omitted_factor_leaves_experiment_unchanged(factor, experiment):
    f = _factor(factor)
    base = _runs(experiment, f.levels[0])
    for level in f.levels[1:]:   # every other level of a factor of more levels
        assert _same(base, _runs(experiment, level)), level


# seed_fraction acts only once the memory outgrows NP/2, which takes the paper's G_max and windows:
# on the compiled engine (the same runs as the numpy one's, test_kernels_match_reference), ~100x cheaper
@pytest.mark.parametrize("factor,experiment,g_max,t_final,engine", [("survival", "exp2", 3, 0.15, "numpy"),
                                                                    ("decision_set", "exp1", 3, 0.15, "numpy"),
                                                                    ("seed_fraction", "exp1", 50, 0.5, "numba")])
def test_the_check_sees_a_listed_factor_change_its_experiment(factor, experiment, g_max, t_final, engine):
    f = _factor(factor)
    small = {"optimiser.G_max": g_max, "plant.t_final": t_final, "optimiser.engine": engine}
    assert not _same(_runs(experiment, f.levels[0], **small), _runs(experiment, f.levels[1], **small))
