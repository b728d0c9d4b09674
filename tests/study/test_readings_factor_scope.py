"""The study's factor scopes: a factor left out of an experiment cannot change that experiment.

configs/readings/study.yaml lists, per factor, the experiments it is put into; the others keep
their config so their runs are shared across design points. That is only sound if the factor's
alternative level gives bit-identical runs there, which this checks on a small run of every
algorithm of each such experiment (and, as a control, that the check sees a change where the
factor is listed).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from motorde.study import design as readings
from motorde.runner.config import load_yaml
from motorde.families import get_family

# every case runs its own small configs
pytestmark = pytest.mark.spread

ROOT = Path(__file__).resolve().parents[2]
STUDY = readings.load_study(ROOT / "configs" / "readings" / "study.yaml")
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


def _factor(name: str) -> readings.Factor:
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
