"""The committed study's designs: balanced, orthogonal two-level columns from pyDOE3, one block per
family or named block (a factor of four levels alone in its own, each level once), and a
follow-up that is the full factorial of its factors with the rest held fixed."""
from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest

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
        others = [f.name for f in STUDY.factors if f.block != block]
        assert (_codes(mine, others) == -1).all()                   # the other blocks at their defaults
        if len(names) == 1:                                         # one factor: each of its levels once
            n_levels = len(next(f for f in STUDY.factors if f.name == names[0]).levels)
            assert m[:, 0].tolist() == readings.level_codes(n_levels)
            continue
        assert len(mine) % 4 == 0 and len(mine) > len(names)        # Plackett-Burman run counts
        assert (m.sum(axis=0) == 0).all()                           # each level half the time
        assert (m.T @ m == len(mine) * np.eye(len(names))).all()    # orthogonal main effects
    assert {b: len(n) for b, n in readings.blocks(STUDY).items()} == {"dc_motor": 20, "rand2dir": 1, "exp4": 9,
                                                                       "cvt": 6}


def test_a_block_of_one_factor_of_four_levels_runs_every_level():
    pts = [p for p in readings.screening_points(STUDY) if p.block == "rand2dir"]
    assert [p.levels(STUDY)["dir_order"] for p in pts] == ["ranking", "pareto_crowding", "feasibility_rules", "draw"]
    assert [readings.overrides(STUDY, p, "exp1")["optimiser.dir_order"] for p in pts[1:]] == \
        ["pareto_crowding", "feasibility_rules", "draw"]
    assert "optimiser.dir_order" not in readings.overrides(STUDY, pts[3], "exp4")
    fol = readings.followup_points(STUDY, ["dir_order"], {"survival": 1}, "rand2dir")
    assert [p.coded["dir_order"] for p in fol] == [-1, 1, 2, 3] and all(p.coded["survival"] == 1 for p in fol)
    assert readings.overlay_values(STUDY, {**{f.name: -1 for f in STUDY.factors}, "dir_order": 2}) == \
        {"optimiser": {"dir_order": "feasibility_rules"}}


def test_exp4_readings_reach_the_algorithms_they_name():
    p = readings.DesignPoint("e", "screening", {f.name: (1 if f.block == "exp4" else -1) for f in STUDY.factors},
                             dict(STUDY.seeds), "exp4")
    cfg = readings.point_configs(STUDY, p)
    nsga2, pso = (next(a for a in cfg["exp4"]["algorithms"] if a["name"] == n)["params"] for n in ("nsga2", "pso"))
    assert nsga2["constraint_handling"] == "feasibility_rules"
    assert (pso["constraint_handling"], pso["form"], pso["topology"], pso["leader"], pso["v_max"]) == \
        ("constrained_domination", "inertia", "ring", "best", None)
    assert (pso["phi1"], pso["phi2"]) == (2.0, 2.0)
    assert cfg["exp4"]["memory"]["enabled"] and cfg["exp4"]["memory"]["seed_fraction"] == 0.0
    assert cfg["exp4"]["decision"]["set"] == "archive"
    base = readings.point_configs(STUDY, readings.baseline_point(STUDY))
    for e in ("exp1", "exp2", "exp3"):   # the block changes Exp 4 alone
        assert readings.run_folder_name(cfg[e]) == readings.run_folder_name(base[e])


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


def test_the_protocols_hash_follows_the_protocol_and_its_rules():
    import copy

    h = readings.protocol_hash(STUDY.protocol)
    assert h == STUDY.protocol_hash and len(h) == 16
    assert readings.protocol_hash(copy.deepcopy(STUDY.protocol)) == h
    moved = copy.deepcopy(STUDY.protocol)
    moved["holdout"] = moved["holdout"][:-1]
    assert readings.protocol_hash(moved) != h
    from unittest import mock

    with mock.patch.object(readings, "PROTOCOL_RULES_VERSION", readings.PROTOCOL_RULES_VERSION + 1):
        assert readings.protocol_hash(STUDY.protocol) != h   # a change of rule is a change of protocol


def test_plackett_burman_for_any_number_of_factors():
    """pyDOE3 builds Plackett-Burman designs of Hadamard orders 2^k, 12 2^k and 20 2^k only: 24,
    27, 35, 40, 43, 48 or 50 factors raised its AssertionError. The next order it builds is used,
    its first n columns (still balanced and orthogonal)."""
    import dataclasses

    study = dataclasses.replace(STUDY, design="plackett_burman")
    for n in (24, 25, 27, 35, 40, 43, 48, 50, 51, 60, 75):
        m = readings.screening_matrix(study, n)
        assert m.shape[1] == n and len(m) % 4 == 0 and len(m) > n
        assert (m.sum(axis=0) == 0).all() and (m.T @ m == len(m) * np.eye(n)).all(), n


def _dc_study(tmp_path, **screening):
    """The committed study's DC-motor block alone (20 factors), with another screening design."""
    import yaml

    raw = yaml.safe_load((ROOT / "configs" / "readings" / "study.yaml").read_text())
    exps = {e: str((ROOT / "configs" / "readings" / p).resolve()) for e, p in raw["experiments"].items()
            if e != "cvt"}
    factors = [f for f in raw["factors"] if "experiments" not in f or "cvt" not in f["experiments"]]
    factors = [f for f in factors if not str(f.get("key", "")).startswith("goal_attainment")]
    raw.update(experiments=exps, factors=factors, screening=screening, out=str(tmp_path / "out"))
    raw["seeds"] = {e: n for e, n in raw["seeds"].items() if e in exps} if isinstance(raw["seeds"], dict) else raw["seeds"]
    for sec in ("followup",):
        if isinstance(raw.get(sec, {}).get("seeds"), dict):
            raw[sec]["seeds"] = {e: n for e, n in raw[sec]["seeds"].items() if e in exps}
    raw.setdefault("fit", {})["reading"] = str(tmp_path / "fit.yaml")
    path = tmp_path / "study.yaml"
    path.write_text(yaml.safe_dump(raw, sort_keys=False))
    return path, len(factors)


def test_a_design_above_the_limit_is_refused_at_plan_and_validate(tmp_path):
    """A fractional factorial of 16 one-letter generators has 65,536 points: `readings --plan` used
    to hang resolving them. It is refused when the study file is read, in one line."""
    from typer.testing import CliRunner

    from motorde.core.errors import ConfigError
    from motorde_cli.main import app

    probe, n = _dc_study(tmp_path)
    letters = "abcdefghijklmnop"
    gens = " ".join(list(letters) + [letters[0] + c for c in letters[1:n - 15]])
    path, n2 = _dc_study(tmp_path, design="fractional_factorial", generators=gens)
    assert n == n2 and len(gens.split()) == n
    with pytest.raises(ConfigError) as exc:
        readings.load_study(path)
    assert exc.value.path == "screening.generators" and "MAX_DESIGN_POINTS" in exc.value.allowed
    for args in (["readings", str(path), "--plan"], ["validate", str(path)]):
        res = CliRunner().invoke(app, args)
        lines = [ln for ln in res.output.splitlines() if ln.strip()]
        assert res.exit_code == 2 and len(lines) == 1 and "65536" in lines[0], res.output
