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
level 1 is +1. A factor with more than two levels (the readings of rand/2/dir's order) is the only
factor of its block; its level j >= 1 is coded j (:func:`level_index`).

The study file's ``protocol`` (the fit and hold-out responses, the exploratory blocks and the tie
rules, docs/readings.md "The protocol") is read here as data; its hash is recorded in every row
of design.csv. Whether its response names exist is checked by ``motorde.study.scoring``, the
module that computes them.
"""
from __future__ import annotations

import copy
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

from motorde.core.errors import ConfigError, UserError
from motorde.runner.config import SweepPoint, _set_path, config_hash, load_yaml, resolve_points
from motorde.runner.overrides import load_with_base

DESIGNS = ("plackett_burman", "fractional_factorial")
OTHERS = ("best", "default")
MAX_DESIGN_POINTS = 512             # screening points of all blocks (each runs every experiment it changes)
FOLLOWUP_MIN, FOLLOWUP_MAX = 2, 6   # the issue asks for 4-6; fewer is allowed for tiny test studies
# The protocol's tie rules: each has one rule, named in the study file so the file states it.
TIE_RULES = {"rank": ("study_order",), "level": ("default",), "fit": ("first_point",)}
PROTOCOL_KEYS = {"fit", "holdout", "nearly_implied", "exploratory", "ties"}
# the version of the rules that turn a protocol into choices (motorde.study.scoring.followup_plan,
# better_levels, choose_fit): part of the protocol's hash, so a change of rule changes the hash
PROTOCOL_RULES_VERSION = 2


@dataclass(frozen=True)
class Factor:
    """One reading ambiguity with two levels (each a mapping of dotted config keys to values).

    ``experiments``: the names (keys of the study's ``experiments``) whose configs the factor is
    put into (default: every experiment whose family has the factor's keys, when that is one
    family); the others keep their default and share runs across the points.
    """

    name: str
    levels: tuple[dict, ...]
    labels: tuple[str, ...]
    experiments: tuple[str, ...]
    block: str = "dc_motor"   # the family of its experiments, or the file's ``block:``: each block has its own designs

    @property
    def keys(self) -> set[str]:
        return {k for lv in self.levels for k in lv}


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
    protocol: dict = field(default_factory=dict)   # the study file's ``protocol`` (docs/readings.md)
    protocol_hash: str = ""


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


def level_index(code) -> int:
    """The level a design code stands for: -1 the default (0); +1 the alternative of a two-level
    factor (1); j >= 1 level j of a factor with more levels."""
    code = int(code)
    return 0 if code < 0 else code


def level_codes(n_levels: int) -> list[int]:
    """The codes of a factor's levels, the default first: [-1, 1] for two, [-1, 1, 2, ...] for more."""
    return [-1] + list(range(1, n_levels))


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
    if value is None:
        return "none"  # not "null": pandas reads that back from design.csv as a missing value
    return str(value)


def _factor(i: int, raw: Any, names: list[str], default_exps: list[str], families: dict[str, str]) -> Factor:
    where = f"factors[{i}]"
    if not isinstance(raw, dict):
        raise ConfigError(where, raw, "a mapping with name, key (or mappings as levels), levels, experiments")
    unknown = sorted(set(raw) - {"name", "key", "levels", "labels", "experiments", "about", "block"})
    if unknown:
        raise ConfigError(f"{where}.{unknown[0]}", raw[unknown[0]], "one of name, key, levels, labels, experiments, "
                          "about, block")
    name = _need(raw, "name", str, where + ".", "a factor name")
    levels = raw.get("levels")
    if not isinstance(levels, list) or len(levels) < 2:
        raise ConfigError(f"{where}.levels", levels, "a list of two levels (or more, for the only factor of a "
                          "block), the default first")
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
    if any(maps[i] == maps[j] for i in range(len(maps)) for j in range(i)):
        raise ConfigError(f"{where}.levels", levels, "different levels")
    if "labels" in raw:  # short names of the levels, for design.csv and the documents
        given = raw["labels"]
        if not isinstance(given, list) or len(given) != len(levels) or \
                not all(isinstance(x, str) and x for x in given) or len(set(given)) != len(given):
            raise ConfigError(f"{where}.labels", given, f"{len(levels)} distinct names, one per level")
        labels = tuple(given)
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
    known = {"study", "description", "out", "seeds", "experiments", "set", "factors", "screening", "followup", "fit",
             "protocol"}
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
        family = fams.pop()
        block = f.get("block", family)
        if not isinstance(block, str) or not block or block in families.values() and block != family:
            raise ConfigError(f"factors[{i}].block", block, f"a block name: {family} (the family of its experiments, "
                              "the default) or a name of its own that is no other family's")
        factors.append(Factor(fac.name, fac.levels, fac.labels, fac.experiments, block))
    factors = tuple(factors)
    seen = set()
    for f in factors:
        if f.name in seen:
            raise ConfigError("factors", f.name, "distinct factor names")
        seen.add(f.name)
    _check_blocks(factors)
    scr = _section(raw, "screening", {"design", "generators"})
    design = scr.get("design", "plackett_burman")
    if design not in DESIGNS:
        raise ConfigError("screening.design", design, ", ".join(DESIGNS))
    gens = scr.get("generators")
    if design == "fractional_factorial":
        if not isinstance(gens, str) or len(gens.split()) != len(factors):
            raise ConfigError("screening.generators", gens, f"a generator string of {len(factors)} words "
                              "(one per factor, e.g. 'a b c ab ac bc abc')")
    _check_design_size(design, gens, [f.block for f in factors])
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
    protocol = _protocol(raw.get("protocol"))
    fit_reading = path.parent / str(fit.get("reading", "paper_fit.yaml"))
    _refuse_input(fit_reading, path, experiments)
    return Study(path, name, out, seeds, experiments, common, common_exps, factors, design, gens, k, others, fol_seeds,
                 fit_reading, fit_out,
                 Path(str(fit.get("report", fit_out / "report"))), fit_seeds, str(raw.get("description", "")),
                 protocol, protocol_hash(protocol))


def _check_blocks(factors: tuple[Factor, ...]) -> None:
    """A factor of more than two levels is alone in its block; no two factors, of one block or of
    two, set the same key of the same experiment (their effects could not be told apart, and a
    point at +1 on both, or the fitted reading that joins the blocks' best points, would not be
    one reading)."""
    by_block: dict[str, list[int]] = {}
    for i, f in enumerate(factors):
        by_block.setdefault(f.block, []).append(i)
    for block, idx in by_block.items():
        many = [i for i in idx if len(factors[i].levels) > 2]
        if many and len(idx) > 1:
            i = many[0]
            raise ConfigError(f"factors[{i}].levels", [factors[i].labels[j] for j in range(len(factors[i].levels))],
                              f"two levels: block {block} has other factors, and a factor of more levels is the only "
                              "factor of its block (give it `block: NAME`)")
    for i, a in enumerate(factors):  # every pair: a key's first owner alone would miss a later overlap
        for j, b in enumerate(factors[:i]):
            shared = sorted(a.keys & b.keys)
            if shared and set(a.experiments) & set(b.experiments):
                raise ConfigError(f"factors[{i}].key", shared[0], f"a key no other factor sets in the same "
                                  f"experiments (factor {b.name}, factors[{j}], sets it too: their effects could "
                                  "not be told apart)")


def _str_list(value: Any, where: str) -> list[str]:
    if not isinstance(value, list) or not all(isinstance(v, str) and v for v in value):
        raise ConfigError(where, value, "a list of response names (columns of design.csv)")
    return list(value)


def _protocol(raw: Any) -> dict:
    """The study file's ``protocol`` as plain data (docs/readings.md, "The protocol"): ``fit`` and
    ``holdout`` (lists of responses, disjoint), ``nearly_implied`` (hold-out responses nearly
    implied by the fitted ones), ``exploratory`` (block -> the responses that rank that block's
    follow-up; only for blocks that change no fit response) and ``ties`` (the tie rules, each
    named). Response names are checked by ``study.scoring.check_protocol``."""
    allowed = "a mapping with fit, holdout, nearly_implied, exploratory, ties (docs/readings.md, 'The protocol')"
    if not isinstance(raw, dict):
        raise ConfigError("protocol", "(missing)" if raw is None else raw, allowed)
    unknown = sorted(set(raw) - PROTOCOL_KEYS)
    if unknown:
        raise ConfigError(f"protocol.{unknown[0]}", raw[unknown[0]], "one of " + ", ".join(sorted(PROTOCOL_KEYS)))
    fit = _str_list(raw.get("fit"), "protocol.fit")
    if not fit:
        raise ConfigError("protocol.fit", fit, "at least one fit response (fit_loss)")
    hold = _str_list(raw.get("holdout"), "protocol.holdout")
    both = sorted(set(fit) & set(hold))
    if both:
        raise ConfigError("protocol.holdout", both[0], "responses that are not fit responses (a response is fitted "
                          "or held out, never both)")
    implied = _str_list(raw.get("nearly_implied", []), "protocol.nearly_implied")
    extra = sorted(set(implied) - set(hold))
    if extra:
        raise ConfigError("protocol.nearly_implied", extra[0], "hold-out responses (of protocol.holdout)")
    expl = raw.get("exploratory", {}) or {}
    if not isinstance(expl, dict):
        raise ConfigError("protocol.exploratory", expl, "a mapping of block names to the responses that rank "
                          "their follow-up")
    expl = {str(b): _str_list(v, f"protocol.exploratory.{b}") for b, v in expl.items()}
    ties = raw.get("ties", {}) or {}
    if not isinstance(ties, dict) or set(ties) != set(TIE_RULES):
        raise ConfigError("protocol.ties", ties, "a mapping naming each tie rule: " + ", ".join(
            f"{k}: {v[0]}" for k, v in TIE_RULES.items()))
    for k, v in ties.items():
        if v not in TIE_RULES[k]:
            raise ConfigError(f"protocol.ties.{k}", v, ", ".join(TIE_RULES[k]))
    return {"fit": fit, "holdout": hold, "nearly_implied": implied, "exploratory": expl, "ties": dict(ties)}


def protocol_hash(protocol: dict) -> str:
    """16 hex digits identifying the protocol and the version of the rules that apply it."""
    from motorde.runner.config import stable_hash

    return stable_hash({"protocol": protocol, "rules": PROTOCOL_RULES_VERSION})[:16]


def _refuse_input(fit_reading: Path, study_path: Path, experiments: dict[str, Path]) -> None:
    """``fit.reading`` is written by the study: it may not be one of the files the study reads
    (the study file, an experiment's config or a base it names)."""
    from motorde.runner.overrides import load_with_base

    inputs = [study_path]
    for cfg in experiments.values():
        load_with_base(cfg, files=inputs)
    target = _real(fit_reading)
    for p in inputs:
        if _real(p) == target:
            raise ConfigError("fit.reading", str(fit_reading), "a file the study does not read (this one is "
                              f"{'the study file' if p == study_path else 'one of its experiments configs'}: "
                              f"{p}; writing the fitted overlay there would overwrite it)")


def _real(p: Path) -> Path:
    try:
        return Path(p).resolve()
    except (OSError, RuntimeError):
        return Path(p).absolute()


def pb_columns(n: int) -> int:
    """The factor count to ask pyDOE3's Plackett-Burman design for: ``n``, or the next count whose
    run number (the multiple of 4 above it) is a Hadamard order pyDOE3 builds (2^k, 12 2^k,
    20 2^k); its first ``n`` columns are an orthogonal two-level design for ``n`` factors."""
    m = n
    while True:
        rows = 4 * (m // 4 + 1)
        if any(rows % base == 0 and ((rows // base) & (rows // base - 1)) == 0 for base in (1, 12, 20)):
            return m
        m += 1


def _fracfact_rows(gens: str) -> int:
    """The run count of pyDOE3's fractional factorial: 2 ** (number of one-letter words)."""
    import re

    words = [w for w in re.split(r"[-+\s]", gens.lower()) if w]
    return 2 ** sum(1 for w in words if len(w) == 1)


def _check_design_size(design: str, gens: str | None, blocks_of: list[str]) -> None:
    """ConfigError when the screening design has more than MAX_DESIGN_POINTS points (counted
    from the design's formula, before pyDOE3 builds anything)."""
    if design == "fractional_factorial":
        n = _fracfact_rows(str(gens))
        if n > MAX_DESIGN_POINTS:
            raise ConfigError("screening.generators", gens, f"a design of at most MAX_DESIGN_POINTS = "
                              f"{MAX_DESIGN_POINTS} points (2 ** one-letter words: this one has {n})")
        return
    sizes: dict[str, int] = {}
    for b in blocks_of:
        sizes[b] = sizes.get(b, 0) + 1
    n = sum(2 if k == 1 else 4 * (pb_columns(k) // 4 + 1) for k in sizes.values())
    if n > MAX_DESIGN_POINTS:
        raise ConfigError("factors", f"{len(blocks_of)} factors", f"a screening design of at most MAX_DESIGN_POINTS"
                          f" = {MAX_DESIGN_POINTS} points (Plackett-Burman: this one has {n})")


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
