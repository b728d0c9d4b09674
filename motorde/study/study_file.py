"""The reading-robustness study's file (``configs/readings/study.yaml``): its factors, blocks,
seeds, designs and protocol, read and checked into a :class:`Study`.

Each factor is an ambiguity of the paper with two levels (or more), the first the literal default.
Levels are coded like the design libraries code them: level index 0 (the default) is -1, level 1
is +1; a factor with more than two levels (the readings of rand/2/dir's order) is the only factor
of its block, and its level j >= 1 is coded j (:func:`level_index`).

The study file's ``protocol`` (the fit and hold-out responses, the exploratory blocks and the tie
rules, docs/readings.md "The protocol") is read here as data; its hash is recorded in every row
of design.csv. Whether its response names exist is checked by ``motorde.study.effects``, beside
the rules that apply it.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any


from motorde.core.errors import ConfigError
from motorde.runner.config import load_yaml
from motorde.runner.overrides import load_with_base

DESIGNS = ("plackett_burman", "fractional_factorial")
OTHERS = ("best", "default")
MAX_DESIGN_POINTS = 512             # screening points of all blocks (each runs every experiment it changes)
FOLLOWUP_MIN, FOLLOWUP_MAX = 2, 6   # the issue asks for 4-6; fewer is allowed for tiny test studies
# The protocol's tie rules: each has one rule, named in the study file so the file states it.
TIE_RULES = {"rank": ("study_order",), "level": ("default",), "fit": ("first_point",)}
PROTOCOL_KEYS = {"fit", "holdout", "nearly_implied", "exploratory", "ties"}
# the version of the rules that turn a protocol into choices (motorde.study.effects.followup_plan,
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
    named). Response names are checked by ``study.effects.check_protocol``."""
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

