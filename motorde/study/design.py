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

Design points are coded like the design libraries code them: level index 0 (the default) is -1,
level 1 is +1.
"""
from __future__ import annotations

import copy
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from motorde.core.errors import ConfigError, UserError
from motorde.runner.config import SweepPoint, _set_path, config_hash, flatten, load_yaml, resolve_points
from motorde.runner.overrides import load_with_base

DESIGNS = ("plackett_burman", "fractional_factorial")
OTHERS = ("best", "default")
FOLLOWUP_MIN, FOLLOWUP_MAX = 2, 6   # the issue asks for 4-6; fewer is allowed for tiny test studies


@dataclass(frozen=True)
class Factor:
    """One reading ambiguity with two levels (each a mapping of dotted config keys to values).

    ``experiments``: the names (keys of the study's ``experiments``) whose configs the factor is
    put into (default: every experiment whose family has the factor's keys, when that is one
    family); the others keep their default and share runs across the points.
    """

    name: str
    levels: tuple[dict, dict]
    labels: tuple[str, str]
    experiments: tuple[str, ...]
    block: str = "dc_motor"   # the family of its experiments: each block has its own designs


@dataclass(frozen=True)
class Study:
    path: Path
    name: str
    out: Path
    seeds: dict[str, int]                 # experiment -> seeds per point (baseline and screening)
    experiments: dict[str, Path]          # name -> config file
    common: dict                          # dotted key -> value (``set:``) put into the experiments
    common_experiments: tuple[str, ...]   # whose family has all those keys
    factors: tuple[Factor, ...]
    design: str
    generators: str | None
    followup_factors: int
    followup_others: str
    followup_seeds: dict[str, int]        # experiment -> seeds per follow-up point
    fit_reading: Path
    fit_out: Path
    fit_report: Path
    fit_seeds: int
    description: str = ""


@dataclass(frozen=True)
class DesignPoint:
    """One reading: ``coded[f]`` is -1 (factor f at its default) or +1 (its alternative)."""

    id: str
    phase: str                             # baseline | screening | followup
    coded: dict = field(default_factory=dict)
    seeds: dict = field(default_factory=dict)  # experiment -> seeds this point runs and is scored on
    block: str = ""                        # the block whose factors this point varies ("" for the baseline)

    def levels(self, study: Study) -> dict[str, str]:
        return {f.name: f.labels[int(self.coded[f.name] > 0)] for f in study.factors}


# --- the study file ------------------------------------------------------------------------------

def _need(raw: dict, key: str, kind: type, where: str, allowed: str):
    if key not in raw:
        raise ConfigError(f"{where}{key}", "(missing)", allowed)
    value = raw[key]
    if not isinstance(value, kind) or isinstance(value, bool) and kind is not bool:
        raise ConfigError(f"{where}{key}", value, allowed)
    return value


def _label(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    return str(value)


def _factor(i: int, raw: Any, names: list[str], default_exps: list[str], families: dict[str, str]) -> Factor:
    where = f"factors[{i}]"
    if not isinstance(raw, dict):
        raise ConfigError(where, raw, "a mapping with name, key (or mappings as levels), levels, experiments")
    unknown = sorted(set(raw) - {"name", "key", "levels", "experiments", "about"})
    if unknown:
        raise ConfigError(f"{where}.{unknown[0]}", raw[unknown[0]], "one of name, key, levels, experiments, about")
    name = _need(raw, "name", str, where + ".", "a factor name")
    levels = raw.get("levels")
    if not isinstance(levels, list) or len(levels) != 2:
        raise ConfigError(f"{where}.levels", levels, "a list of two levels, the default first")
    key = raw.get("key")
    if key is not None:
        if not isinstance(key, str) or not key:
            raise ConfigError(f"{where}.key", key, "a dotted config key such as optimiser.survival")
        maps = tuple({key: v} for v in levels)
        labels = tuple(_label(v) for v in levels)
    else:
        if not all(isinstance(lv, dict) and lv for lv in levels):
            raise ConfigError(f"{where}.levels", levels, "with no key: two non-empty mappings of dotted keys "
                              "to values")
        maps = tuple(dict(lv) for lv in levels)
        labels = tuple(",".join(f"{k}={_label(v)}" for k, v in lv.items()) for lv in levels)
    if maps[0] == maps[1]:
        raise ConfigError(f"{where}.levels", levels, "two different levels")
    if "experiments" not in raw and not default_exps:
        bad = f"{where}.key" if key is not None else f"{where}.levels"
        raise ConfigError(bad, key if key is not None else levels, "config keys of the study's experiments "
                          "(`motorde options FAMILY` lists them)")
    if "experiments" not in raw and len({families[e] for e in default_exps}) > 1:
        raise ConfigError(f"{where}.experiments", "(missing)", "the experiments the factor changes: its keys "
                          "exist in more than one family (" + ", ".join(default_exps) + ")")
    exps = raw.get("experiments", default_exps)
    if not isinstance(exps, list) or not exps or any(e not in names for e in exps):
        raise ConfigError(f"{where}.experiments", exps, "a non-empty list of the study's experiments: "
                          + ", ".join(names))
    return Factor(name, maps, labels, tuple(exps))


def _seeds(value: Any, where: str, names: list[str]) -> dict[str, int]:
    """Seeds per experiment: one number for all, or a mapping naming every experiment."""
    ok = lambda n: isinstance(n, int) and not isinstance(n, bool) and n >= 1  # noqa: E731
    if ok(value):
        return {e: value for e in names}
    if isinstance(value, dict) and set(value) == set(names) and all(ok(n) for n in value.values()):
        return {e: value[e] for e in names}
    raise ConfigError(where, value, "a positive number of seeds, or a mapping of every experiment ("
                      + ", ".join(names) + ") to one")


def _family_has(family: str, key: str) -> bool:
    """Whether ``key`` is a config key of ``family`` (as a sweep would accept it)."""
    from motorde.runner.config import FAMILY_MODULES, canonical_sweep_key, common_schema
    from motorde.families import get_family

    try:
        canonical_sweep_key(key, {**common_schema(tuple(FAMILY_MODULES)), **get_family(family).SCHEMA})
    except ConfigError:
        return False
    return True


def _section(raw: dict, name: str, known: set[str]) -> dict:
    sec = raw.get(name, {}) or {}
    if not isinstance(sec, dict):
        raise ConfigError(name, sec, "a mapping with keys " + ", ".join(sorted(known)))
    unknown = sorted(set(sec) - known)
    if unknown:
        raise ConfigError(f"{name}.{unknown[0]}", sec[unknown[0]], "one of " + ", ".join(sorted(known)))
    return sec


def load_study(path: str | Path) -> Study:
    """Read and check a study file; paths in it are relative to its folder, outputs to the
    working directory. Raises UserError / ConfigError naming the field."""
    path = Path(path)
    raw = load_yaml(path)
    known = {"study", "description", "out", "seeds", "experiments", "set", "factors", "screening", "followup", "fit"}
    unknown = sorted(set(raw) - known)
    if unknown:
        raise ConfigError(unknown[0], raw[unknown[0]], "one of " + ", ".join(sorted(known)))
    name = _need(raw, "study", str, "", "a study name")
    exps = raw.get("experiments")
    if not isinstance(exps, dict) or not exps:
        raise ConfigError("experiments", exps, "a mapping of experiment names to config files, e.g. exp1: ../exp1.yaml")
    experiments = {}
    for ename, cpath in exps.items():
        if not isinstance(cpath, str) or not (path.parent / cpath).is_file():
            raise ConfigError(f"experiments.{ename}", cpath, f"a config file (relative to {path.parent})")
        experiments[str(ename)] = path.parent / cpath
    seeds = _seeds(raw.get("seeds", 5), "seeds", list(experiments))
    common = raw.get("set", {}) or {}
    if not isinstance(common, dict):
        raise ConfigError("set", common, "a mapping of dotted keys to values (put into every experiment whose "
                          "family has them)")
    facs = raw.get("factors")
    if not isinstance(facs, list) or len(facs) < 2:
        raise ConfigError("factors", facs, "a list of at least two factors")
    families = {e: str(load_with_base(p).get("family", "dc_motor")) for e, p in experiments.items()}

    def having(keys) -> list[str]:  # the experiments whose family has every key
        return [e for e in experiments if all(_family_has(families[e], k) for k in keys)]

    factors = []
    for i, f in enumerate(facs):
        keys = [f["key"]] if isinstance(f, dict) and isinstance(f.get("key"), str) else \
            [k for lv in (f.get("levels") or []) if isinstance(lv, dict) for k in lv] if isinstance(f, dict) else []
        fac = _factor(i, f, list(experiments), having(keys), families)
        fams = {families[e] for e in fac.experiments}
        if len(fams) != 1:
            raise ConfigError(f"factors[{i}].experiments", list(fac.experiments), "experiments of one family "
                              "(a factor belongs to the block of its family)")
        factors.append(Factor(fac.name, fac.levels, fac.labels, fac.experiments, fams.pop()))
    factors = tuple(factors)
    seen = set()
    for f in factors:
        if f.name in seen:
            raise ConfigError("factors", f.name, "distinct factor names")
        seen.add(f.name)
    scr = _section(raw, "screening", {"design", "generators"})
    design = scr.get("design", "plackett_burman")
    if design not in DESIGNS:
        raise ConfigError("screening.design", design, ", ".join(DESIGNS))
    gens = scr.get("generators")
    if design == "fractional_factorial":
        if not isinstance(gens, str) or len(gens.split()) != len(factors):
            raise ConfigError("screening.generators", gens, f"a generator string of {len(factors)} words "
                              "(one per factor, e.g. 'a b c ab ac bc abc')")
    fol = _section(raw, "followup", {"factors", "others", "seeds"})
    k = fol.get("factors", 4)
    if not isinstance(k, int) or isinstance(k, bool) or not FOLLOWUP_MIN <= k <= FOLLOWUP_MAX:
        raise ConfigError("followup.factors", k, f"an integer in [{FOLLOWUP_MIN}, {FOLLOWUP_MAX}] (the factors "
                          "of each block's full factorial; a block with fewer factors takes them all)")
    others = fol.get("others", "best")
    if others not in OTHERS:
        raise ConfigError("followup.others", others, ", ".join(OTHERS))
    fol_seeds = _seeds(fol.get("seeds", raw.get("seeds", 5)), "followup.seeds", list(experiments))
    fit = _section(raw, "fit", {"reading", "out", "report", "seeds"})
    for key in ("reading", "out", "report"):
        if key in fit and not (isinstance(fit[key], str) and fit[key]):
            raise ConfigError(f"fit.{key}", fit[key], "a path")
    fit_seeds = fit.get("seeds", 30)
    if not isinstance(fit_seeds, int) or isinstance(fit_seeds, bool) or fit_seeds < 1:
        raise ConfigError("fit.seeds", fit_seeds, "a positive number of seeds")
    if not isinstance(raw.get("out", "results/readings"), str):
        raise ConfigError("out", raw["out"], "a folder path")
    out = Path(raw.get("out", "results/readings"))
    fit_out = Path(str(fit.get("out", "results/paper_fit")))
    common_exps = tuple(having(list(common)))
    return Study(path, name, out, seeds, experiments, common, common_exps, factors, design, gens, k, others, fol_seeds,
                 path.parent / str(fit.get("reading", "paper_fit.yaml")), fit_out,
                 Path(str(fit.get("report", fit_out / "report"))), fit_seeds, str(raw.get("description", "")))


# --- designs (the matrices come from pyDOE3; nothing here builds one by hand) ----------------------

PREFIX = {"dc_motor": ("s", "f"), "cvt": ("c", "g")}  # point ids: screening, follow-up per block


def blocks(study: Study) -> dict[str, list[str]]:
    """{block: its factor names}, in the study's order. Factors of different blocks change
    different experiments, so each block gets its own designs and the other blocks' factors stay
    at their defaults (those experiments then share the default reading's runs)."""
    out: dict[str, list[str]] = {}
    for f in study.factors:
        out.setdefault(f.block, []).append(f.name)
    return out


def screening_matrix(study: Study, n: int) -> np.ndarray:
    """(points, n) array of -1/+1 for n factors: Plackett-Burman (rows: the multiple of 4 above
    n) or the fractional factorial of ``screening.generators``; one factor: both levels."""
    import pyDOE3

    if n == 1:
        return full_factorial(1)
    if study.design == "plackett_burman":
        m = pyDOE3.pbdesign(n)
    else:
        m = pyDOE3.fracfact(study.generators)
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
        m = screening_matrix(study, len(names))
        width = len(str(len(m)))
        for i in range(len(m)):
            coded = {f.name: -1 for f in study.factors}
            coded.update({n: int(m[i, j]) for j, n in enumerate(names)})
            pts.append(DesignPoint(f"{_prefix(block, 0)}{i + 1:0{width}d}", "screening", coded, dict(study.seeds), block))
    return pts


def followup_points(study: Study, top: list[str], others: dict[str, int], block: str = "dc_motor") -> list[DesignPoint]:
    """The full factorial on ``top`` (factor names of ``block``); the block's other factors at
    ``others[name]`` (default -1), every other block's at -1."""
    names = [f.name for f in study.factors]
    bad = [t for t in top if t not in blocks(study).get(block, [])]
    if bad:
        raise UserError(f"follow-up factor {bad[0]!r} is not a factor of block {block}")
    m = full_factorial(len(top))
    width = len(str(len(m)))
    mine = set(blocks(study)[block])
    pts = []
    for i, row in enumerate(m):
        coded = {n: (int(others.get(n, -1)) if n in mine else -1) for n in names}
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
            out.update(f.levels[int(point.coded[f.name] > 0)])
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
    if j == 0 or j < -1:
        raise ConfigError("--jobs", j, "a positive number of workers, or -1 for all cores")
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
    """Nested option values of a reading for an overlay file: every factor at its alternative
    level (+1) in ``coded``; a factor at its default leaves each experiment's own value, as in
    the design."""
    out: dict = {}
    for f in study.factors:
        if coded[f.name] > 0:
            for key, value in f.levels[1].items():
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
    for block, names in blocks(study).items():
        n_f = 2 ** min(study.followup_factors, len(names))
        touched = {e for f in study.factors if f.block == block for e in f.experiments}
        for e in touched:
            fol[e] += one[e] * n_f
    fit = {e: 0 for e in study.experiments}
    for sp in fit_configs(study, {}):
        fit[sp.name] = len(expand(sp.cfg))
    return {"screening": scr, "followup (at most)": fol, "fit": fit}
