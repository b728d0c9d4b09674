"""The committed study's designs: balanced, orthogonal two-level columns from pyDOE3, one block per
family, and a follow-up that is the full factorial of its factors with the rest held fixed."""
from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np

from motorde.study import design as readings

ROOT = Path(__file__).resolve().parents[2]
STUDY = readings.load_study(ROOT / "configs" / "readings" / "study.yaml")


def _codes(points, names):
    return np.array([[p.coded[n] for n in names] for p in points])


def test_each_block_is_a_balanced_orthogonal_screening_design():
    pts = readings.screening_points(STUDY)
    for block, names in readings.blocks(STUDY).items():
        mine = [p for p in pts if p.block == block]
        m = _codes(mine, names)
        assert len(mine) % 4 == 0 and len(mine) > len(names)        # Plackett-Burman run counts
        assert (m.sum(axis=0) == 0).all()                           # each level half the time
        assert (m.T @ m == len(mine) * np.eye(len(names))).all()    # orthogonal main effects
        others = [f.name for f in STUDY.factors if f.block != block]
        assert (_codes(mine, others) == -1).all()                   # the other block at its defaults
    assert {b: len(n) for b, n in readings.blocks(STUDY).items()} == {"dc_motor": 20, "cvt": 6}


def test_followup_is_the_full_factorial_with_the_rest_fixed():
    names = readings.blocks(STUDY)["dc_motor"]
    top, rest = names[:4], names[4:]
    pts = readings.followup_points(STUDY, top, {rest[0]: 1}, "dc_motor")
    assert sorted(tuple(r) for r in _codes(pts, top)) == sorted(itertools.product((-1, 1), repeat=4))
    assert (_codes(pts, [rest[0]]) == 1).all() and (_codes(pts, rest[1:]) == -1).all()
    assert all(p.seeds == STUDY.followup_seeds for p in pts)


def test_a_point_puts_its_levels_only_into_the_experiments_listed():
    p = readings.DesignPoint("x", "screening", {f.name: 1 for f in STUDY.factors}, dict(STUDY.seeds), "dc_motor")
    assert readings.overrides(STUDY, p, "exp1")["optimiser.survival"] == "j1"
    assert "optimiser.survival" not in readings.overrides(STUDY, p, "exp4")
    assert readings.overrides(STUDY, p, "exp4")["filter.kind"] == "two_tap"
    assert readings.overrides(STUDY, p, "cvt")["goal_attainment.gradients"] == "finite_difference"
    assert "filter.kind" not in readings.overrides(STUDY, p, "cvt")


def test_fit_runs_have_the_run_keys_of_motorde_run_with_the_overlay(tmp_path):
    """results/paper_fit can be rebuilt with `motorde run configs/expN.yaml --reading paper_fit`."""
    import yaml

    from motorde.runner.runner import expand, prepare

    overlay = tmp_path / "fit.yaml"
    overlay.write_text("# a fitted reading\n" + yaml.safe_dump(
        {"reading": {"name": "fit", "family": "dc_motor", "about": "test"},
         "optimiser": {"survival": "j1"}, "decision": {"set": "population"}}))
    pts = {p.name: p.cfg for p in readings.fit_configs(STUDY, {"optimiser.survival": "j1",
                                                                "decision.set": "population"})}
    assert sorted(pts) == ["exp1", "exp2", "exp3", "exp4"]   # the CVT runs are not part of the fit
    for e, cfg in pts.items():
        ours = {s.key for s in expand(cfg)}
        theirs = {s.key for s in expand(prepare(ROOT / "configs" / f"{e}.yaml", readings=[str(overlay)],
                                                seeds=STUDY.fit_seeds))}
        assert ours == theirs, e
