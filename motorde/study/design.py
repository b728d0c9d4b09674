"""The reading-robustness study (issue 12): design points over the papers' reading options, run.

A *study file* (``configs/readings/study.yaml``) names the experiments every design point runs
(Exp 1-4, and the CVT goal-attainment runs for claim D1) and the *factors*: each an ambiguity of
the paper with two levels, the first the literal default. A design point is one level per
factor, i.e. a set of dotted-key overrides; they are put into each experiment's raw config with
the sweep machinery's ``_set_path`` and validated like any config (no second override
implementation).

Layout of the study's ``out`` folder (default ``results/readings/``):

  experiments/<experiment>-<hash>/   one experiment under one reading, named by its config hash
                                     (the runner's usual folder: runs/, runs.csv, resolved_config.yaml)
  points/<point id>/<experiment>     a relative symlink to the experiments/ folder of that point's
                                     reading, so ``points/<id>/`` is an ordinary results folder
                                     (``motorde stats results/readings/points/s07`` works)

Folders are named by the hash of the resolved config, so two points that give an experiment the
same config share its runs: a factor that cannot change an experiment (``survival`` for NSGA-II,
``decision.set`` without a memory) is listed only for the experiments it changes, and the other
experiments keep the default config and are computed once. The runner caches by run key, so an
interrupted study resumes where it stopped.

Design points are coded as :mod:`motorde.study.study_file` codes the factors' levels (-1 the
default, +1 the alternative, j level j of a factor of more levels).
"""
from __future__ import annotations

import copy
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from motorde.core.errors import ConfigError, UserError
from motorde.runner.config import SweepPoint, _set_path, config_hash, resolve_points
from motorde.runner.overrides import load_with_base
from motorde.study.study_file import Study, level_codes, level_index, pb_columns


@dataclass(frozen=True)
class DesignPoint:
    """One reading: ``coded[f]`` is -1 (factor f at its default) or +1 (its alternative)."""

    id: str
    phase: str                             # baseline | screening | followup
    coded: dict = field(default_factory=dict)
    seeds: dict = field(default_factory=dict)  # experiment -> seeds this point runs and is scored on
    block: str = ""                        # the block whose factors this point varies ("" for the baseline)

    def levels(self, study: Study) -> dict[str, str]:
        return {f.name: f.labels[level_index(self.coded[f.name])] for f in study.factors}


# --- designs (the matrices come from pyDOE3; nothing here builds one by hand) ----------------------

# point ids: screening, follow-up per block
PREFIX = {"dc_motor": ("s", "f"), "cvt": ("c", "g"), "exp4": ("e", "h"), "rand2dir": ("r", "q")}


def blocks(study: Study) -> dict[str, list[str]]:
    """{block: its factor names}, in the study's order. Factors of different blocks change
    different experiments, so each block gets its own designs and the other blocks' factors stay
    at their defaults (those experiments then share the default reading's runs)."""
    out: dict[str, list[str]] = {}
    for f in study.factors:
        out.setdefault(f.block, []).append(f.name)
    return out


def screening_matrix(study: Study, n: int, n_levels: int = 2) -> np.ndarray:
    """(points, n) array of -1/+1 for n factors: Plackett-Burman (rows: the multiple of 4 above
    n, or above :func:`pb_columns` where pyDOE3 builds no design of that order) or the
    fractional factorial of ``screening.generators``; one factor: every level (``n_levels`` of
    them, coded by :func:`level_codes`)."""
    import pyDOE3

    if n == 1:
        return np.asarray(level_codes(n_levels), dtype=int)[:, None]
    if study.design == "plackett_burman":
        m = pyDOE3.pbdesign(pb_columns(n))  # e.g. 24 factors: 28 runs is no order pyDOE3 builds, 32 is
    else:
        try:
            m = pyDOE3.fracfact(study.generators)
        except (ValueError, AssertionError, IndexError) as exc:
            raise ConfigError("screening.generators", study.generators, f"a generator string pyDOE3 accepts ({exc})")
    return np.asarray(m, dtype=int)[:, :n]


def full_factorial(k: int) -> np.ndarray:
    """(2**k, k) array of -1/+1, every combination once."""
    import pyDOE3

    return np.asarray(pyDOE3.ff2n(k), dtype=int)


def baseline_point(study: Study) -> DesignPoint:
    return DesignPoint("default", "baseline", {f.name: -1 for f in study.factors}, dict(study.seeds))


def _prefix(block: str, phase: int) -> str:
    return PREFIX.get(block, (f"{block}-s", f"{block}-f"))[phase]


def screening_points(study: Study) -> list[DesignPoint]:
    pts = []
    for block, names in blocks(study).items():
        if study.design == "fractional_factorial" and len(blocks(study)) > 1:
            raise ConfigError("screening.design", study.design, "plackett_burman when the factors form more than one "
                              "block (the generators name every factor)")
        n_levels = len(next(f for f in study.factors if f.name == names[0]).levels)
        m = screening_matrix(study, len(names), n_levels)
        width = len(str(len(m)))
        for i in range(len(m)):
            coded = {f.name: -1 for f in study.factors}
            coded.update({n: int(m[i, j]) for j, n in enumerate(names)})
            pts.append(DesignPoint(f"{_prefix(block, 0)}{i + 1:0{width}d}", "screening", coded, dict(study.seeds), block))
    return pts


def followup_matrix(study: Study, top: list[str]) -> np.ndarray:
    """The full factorial on ``top``: ``pyDOE3.ff2n`` for two-level factors, every level of a
    factor with more (alone in its block, so then ``top`` is that factor)."""
    levels = {f.name: len(f.levels) for f in study.factors}
    if len(top) == 1 and levels[top[0]] > 2:
        return np.asarray(level_codes(levels[top[0]]), dtype=int)[:, None]
    return full_factorial(len(top))


def followup_points(study: Study, top: list[str], others: dict[str, int], block: str = "dc_motor") -> list[DesignPoint]:
    """The full factorial on ``top`` (factor names of ``block``); every other factor at
    ``others[name]`` (default -1: the caller puts there the factors it fixes elsewhere, the other
    fitted blocks' included)."""
    names = [f.name for f in study.factors]
    bad = [t for t in top if t not in blocks(study).get(block, [])]
    if bad:
        raise UserError(f"follow-up factor {bad[0]!r} is not a factor of block {block}")
    m = followup_matrix(study, top)
    width = len(str(len(m)))
    pts = []
    for i, row in enumerate(m):
        coded = {n: int(others.get(n, -1)) for n in names}
        coded.update({t: int(v) for t, v in zip(top, row)})
        pts.append(DesignPoint(f"{_prefix(block, 1)}{i + 1:0{width}d}", "followup", coded,
                               dict(study.followup_seeds), block))
    return pts


# --- from a point to runnable configs -------------------------------------------------------------

def overrides(study: Study, point: DesignPoint, experiment: str) -> dict[str, Any]:
    """The dotted-key overrides ``point`` puts into ``experiment`` (the study's ``set:`` first)."""
    out = dict(study.common) if experiment in study.common_experiments else {}
    for f in study.factors:
        if experiment in f.experiments:
            out.update(f.levels[level_index(point.coded[f.name])])
    return out


def experiment_config(study: Study, experiment: str, values: dict[str, Any], seeds: int, out: Path) -> dict:
    """The resolved config of ``experiment`` with ``values`` set (validated like a config file)."""
    raw = copy.deepcopy(load_with_base(study.experiments[experiment]))
    raw.pop("sweep", None)
    raw["experiment"] = experiment
    for key, value in values.items():
        _set_path(raw, key, copy.deepcopy(value), f"{study.path}: {key}")
    raw["seeds"], raw["out"] = seeds, str(out)
    try:
        cfg, _ = resolve_points(raw)
    except ConfigError as exc:
        raise ConfigError(f"{study.path}: {experiment}: {exc.path}", exc.value, exc.allowed) from None
    return cfg


def run_folder_name(cfg: dict) -> str:
    return f"{cfg['experiment']}-{config_hash(cfg)}"


def point_configs(study: Study, point: DesignPoint) -> dict[str, dict]:
    """{experiment: resolved config} of one design point; each runs in ``<out>/experiments/<folder>``."""
    runs = study.out / "experiments"
    out = {}
    for e in study.experiments:
        cfg = experiment_config(study, e, overrides(study, point, e), point.seeds[e], runs)
        cfg["out"] = str(runs)
        out[e] = cfg
    return out


def point_dir(study: Study, point: DesignPoint) -> Path:
    return study.out / "points" / point.id


def link_point(study: Study, point: DesignPoint, configs: dict[str, dict]) -> Path:
    """Make ``points/<id>/<experiment>`` relative symlinks to the point's run folders."""
    pdir = point_dir(study, point)
    pdir.mkdir(parents=True, exist_ok=True)
    for e, cfg in configs.items():
        link = pdir / e
        target = os.path.relpath(study.out / "experiments" / run_folder_name(cfg), pdir)
        if link.is_symlink() and os.readlink(link) == target:
            continue
        if link.is_symlink() or link.exists():
            link.unlink()
        link.symlink_to(target, target_is_directory=True)
    return pdir


def sweep_points(configs: list[dict]) -> list[SweepPoint]:
    """Distinct run folders among ``configs`` as runner points (folder = out/name)."""
    seen: dict[str, SweepPoint] = {}
    for cfg in configs:
        name = run_folder_name(cfg)
        key = str(Path(cfg["out"]) / name)
        if key not in seen:
            c = dict(cfg)
            seen[key] = SweepPoint(name, {}, c)
    return list(seen.values())


def execution(study: Study, jobs: int | None, backend: str | None, scheduler: str | None) -> dict:
    """The execution keys the runner needs for the batch (validated as a config would be)."""
    from motorde.runner.config import BACKENDS

    b = backend or "loky"
    if b not in BACKENDS:
        raise ConfigError("--backend", b, ", ".join(BACKENDS))
    if b == "dask" and not scheduler:
        raise ConfigError("--scheduler", scheduler, "a Dask scheduler address such as tcp://host:8786 "
                          "(backend dask needs one)")
    j = -1 if jobs is None else jobs
    if j == 0 or j < -1 or j > 4096:
        raise ConfigError("--jobs", j, "a number of workers in [1, 4096], or -1 for all cores")
    return {"experiment": study.name, "out": str(study.out), "jobs": j, "backend": b, "scheduler": scheduler}


def run_design(study: Study, points: list[DesignPoint], exec_cfg: dict, *, force: bool = False,
               progress: Callable[[int, int, str], None] | None = None):
    """Run every experiment of every point as one batch (cached runs skipped) and link the
    points' folders. Returns the runner's BatchReport (BatchInterrupted on Ctrl-C)."""
    from motorde.runner.runner import run_points

    per_point = [(p, point_configs(study, p)) for p in points]
    for p, cfgs in per_point:
        link_point(study, p, cfgs)
    batch = sweep_points([c for _, cfgs in per_point for c in cfgs.values()])
    return run_points(exec_cfg, batch, force=force, progress=progress)


def overlay_values(study: Study, coded: dict[str, int]) -> dict:
    """Nested option values of a reading for an overlay file: every factor at a level other than
    its default in ``coded``; a factor at its default leaves each experiment's own value, as in
    the design."""
    out: dict = {}
    for f in study.factors:
        if coded[f.name] > 0:
            for key, value in f.levels[level_index(coded[f.name])].items():
                _set_path(out, key, copy.deepcopy(value), f"factors.{f.name}")
    return out


def write_overlay(study: Study, values: dict, about: str) -> Path:
    """Write ``fit.reading``: a reading overlay (``reading:`` block, then the values) that
    ``motorde run --reading`` applies like any other."""
    import yaml

    doc = {"reading": {"name": study.fit_reading.stem, "family": "dc_motor", "about": about}, **values}
    study.fit_reading.parent.mkdir(parents=True, exist_ok=True)
    study.fit_reading.write_text(f"# generated by `motorde readings {study.path}`; do not edit by hand\n"
                                 + yaml.safe_dump(doc, sort_keys=False, width=100))
    return study.fit_reading


def fit_configs(study: Study, values: dict[str, Any]) -> list[SweepPoint]:
    """The fitted reading's runs: every DC-motor experiment with ``values`` (dotted keys, the
    overlay's) after the study's ``set:``, at ``fit.seeds`` seeds, into ``fit.out/<experiment>/``
    (one runs.csv per experiment, laid out as ``make reproduce`` lays out results/)."""
    pts = []
    for e, path in study.experiments.items():
        if load_with_base(path).get("family", "dc_motor") != "dc_motor":
            continue
        common = study.common if e in study.common_experiments else {}
        cfg = experiment_config(study, e, {**common, **values}, study.fit_seeds, study.fit_out)
        pts.append(SweepPoint(e, {}, cfg))
    return pts


def count_runs(study: Study, points: list[DesignPoint]) -> dict[str, int]:
    """Runs per experiment that ``points`` need (shared run folders counted once)."""
    from motorde.runner.runner import expand

    out = {e: 0 for e in study.experiments}
    seen = set()
    for p in points:
        for e, cfg in point_configs(study, p).items():
            name = run_folder_name(cfg)
            if name not in seen:
                seen.add(name)
                out[e] += len(expand(cfg))
    return out


def plan_counts(study: Study) -> dict[str, dict[str, int]]:
    """Runs per phase and experiment: the screening (exact), the follow-up (an upper bound: its
    factors are known only after the screening; here every point is taken as new) and the fit."""
    from motorde.runner.runner import expand

    scr = count_runs(study, [baseline_point(study)] + screening_points(study))
    one = count_runs(study, [DesignPoint("f", "followup", baseline_point(study).coded, dict(study.followup_seeds))])
    fol = {e: 0 for e in study.experiments}
    n_levels = {f.name: len(f.levels) for f in study.factors}
    for block, names in blocks(study).items():
        n_f = n_levels[names[0]] if len(names) == 1 else 2 ** min(study.followup_factors, len(names))
        touched = {e for f in study.factors if f.block == block for e in f.experiments}
        for e in touched:
            fol[e] += one[e] * n_f
    fit = {e: 0 for e in study.experiments}
    for sp in fit_configs(study, {}):
        fit[sp.name] = len(expand(sp.cfg))
    return {"screening": scr, "followup (at most)": fol, "fit": fit}
