"""The CVT SQP reading options reach the solver: `goal_attainment.*` keys become SQPSettings,
`objective_space: printed` runs eq. (25) on the raw Phi; at their defaults the new keys leave
the run keys of stored results unchanged, any other value changes them."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from motorde.families.cvt import family as cvt_family
from motorde.runner.runner import expand, prepare
from motorde.optimisers.goal_attainment import GAResult

CONFIG = Path(__file__).resolve().parents[3] / "configs" / "cvt_goal_attainment.yaml"


def _capture(monkeypatch):
    seen = {}

    def fake(problem, start, weights, goals, settings=None, **kw):
        seen.update(problem=problem, goals=goals, settings=settings)
        return GAResult(np.asarray(start), np.ones(2), 0.0, True, 0, "ok", 0, 0, 0.0, 0.0)

    monkeypatch.setattr(cvt_family, "goal_attainment", fake)
    return seen


def _table_ii_run(cfg):
    alg = next(a for a in cfg["algorithms"] if a["name"] == "goal_attainment")
    return alg, next(v for v in alg["variants"] if v["name"] == "table_II/run01")


@pytest.mark.parametrize("space, normalised", [("normalised", True), ("printed", False)])
def test_objective_space_chooses_the_units_of_the_goal_constraints(monkeypatch, space, normalised):
    seen = _capture(monkeypatch)
    cfg = prepare(CONFIG, sets=[f"goal_attainment.objective_space={space}"])
    cvt_family.execute(cfg, *_table_ii_run(cfg), 0)
    assert seen["problem"].normalised is normalised
    assert list(seen["goals"]) == [1.0, 1.0]


def test_settings_carry_every_option(monkeypatch):
    seen = _capture(monkeypatch)
    cfg = prepare(CONFIG, sets=["goal_attainment.ode_failure=diverge", "goal_attainment.gradients=finite_difference",
                                "goal_attainment.scaling=none", "goal_attainment.max_evaluations=600",
                                "goal_attainment.maxiter=400", "goal_attainment.ftol=1e-6",
                                "goal_attainment.box_bounds=false"])
    cvt_family.execute(cfg, *_table_ii_run(cfg), 0)
    s = seen["settings"]
    assert (s.ode_failure, s.gradients, s.scaling, s.max_evaluations, s.maxiter, s.ftol, s.box_bounds) == \
        ("diverge", "finite_difference", "none", 600, 400, 1e-6, False)


def test_defaults_keep_the_stored_run_keys_and_other_values_change_them():
    import pandas as pd

    stored = set(pd.read_csv(CONFIG.parents[1] / "results" / "cvt_goal_attainment" / "runs.csv")["run_key"])
    keys = {s.key for s in expand(prepare(CONFIG))}
    assert keys == stored  # the options added later are not hashed at their defaults
    explicit = {s.key for s in expand(prepare(CONFIG, sets=["goal_attainment.ode_failure=penalise",
                                                            "goal_attainment.max_evaluations=null"]))}
    assert explicit == keys
    for item in ("goal_attainment.ode_failure=diverge", "goal_attainment.gradients=finite_difference",
                 "goal_attainment.scaling=none", "goal_attainment.max_evaluations=600",
                 "goal_attainment.objective_space=printed", "goal_attainment.box_bounds=false"):
        assert not ({s.key for s in expand(prepare(CONFIG, sets=[item]))} & keys), item
