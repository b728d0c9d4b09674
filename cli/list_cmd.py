"""`motorde list configs|algorithms|variants|runs|families|plants|controllers [TARGET]`: what there
is to run or to look at, motorde's own and what the plugins registered."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Optional

import typer
from rich.console import Console

from motorde.core.errors import UserError
from motorde_cli import complete
from motorde_cli.errors import print_error

err = Console(stderr=True)
WHAT = ("configs", "algorithms", "variants", "runs", "families", "plants", "controllers")


def config_family(raw: dict) -> str:
    """What a config file is, read from the file itself (its ``base:`` chain already merged): a
    reading study, a reading overlay of a family, a CVT calibration, or an experiment's family."""
    from motorde.runner.kind import config_kind

    kind = config_kind(raw)
    if kind == "study":
        return "reading study"
    if kind == "overlay":
        family = raw["reading"].get("family", "?") if isinstance(raw["reading"], dict) else "?"
        return f"reading overlay ({family})"
    if kind == "calibration":
        return "cvt calibration"
    return str(raw.get("family", "dc_motor"))


def _configs(folder: Path) -> list[dict]:
    from motorde.runner.overrides import load_with_base

    if not folder.is_dir():
        raise UserError(f"configs folder {folder}: not a directory")
    recs = []
    for path in sorted(folder.rglob("*.y*ml")):
        try:
            raw = load_with_base(path)
        except UserError as exc:
            recs.append({"config": str(path), "experiment": "", "family": "", "description": f"(unreadable: {exc})"})
            continue
        if not isinstance(raw, dict):
            continue
        desc = raw["reading"].get("about", "") if isinstance(raw.get("reading"), dict) else raw.get("description", "")
        recs.append({"config": str(path), "experiment": str(raw.get("experiment", "")), "family": config_family(raw),
                     "description": " ".join(str(desc or "").split())})
    return recs


def _algorithms(family: Optional[str]) -> list[dict]:
    from motorde.families import FAMILY_MODULES, get_family

    if family is not None and family not in FAMILY_MODULES:
        raise UserError(f"family: {family!r} is not valid; allowed: {', '.join(FAMILY_MODULES)}")
    recs = []
    for fam in [family] if family else list(FAMILY_MODULES):
        mod = get_family(fam)
        names = mod.algorithm_names() if hasattr(mod, "algorithm_names") else getattr(mod, "ALGORITHMS", ())
        recs += [{"family": fam, "algorithm": n} for n in names]
    return recs


def _by(kind: str, name: str) -> str:
    """Who registered ``name``: motorde, or the plugin (its module name)."""
    from motorde.core import plugins

    who = plugins.owner(kind, name)
    return "motorde" if who in (None, plugins.BUILTIN) else who


def _families() -> list[dict]:
    from motorde.families import FAMILY_MODULES, family_names

    family_names()  # the installed plugins' families too
    return [{"family": n, "registered by": _by("family", n),
             "module": v if isinstance(v, str) else getattr(v, "__name__", "")} for n, v in FAMILY_MODULES.items()]


def _plants() -> list[dict]:
    from motorde.core import plugins
    from motorde.problems.online_window import PLANTS

    plugins.load_entry_points()
    return [{"plant": n, "states": ", ".join(p.state_names) or str(p.n_x),
             "parameters": ", ".join(p.param_names) or str(p.n_p), "fast path": p.jit is not None,
             "registered by": _by("plant", n)} for n, p in PLANTS.items()]


def _controllers() -> list[dict]:
    from motorde.core import plugins
    from motorde.problems.online_window import CONTROLLERS

    plugins.load_entry_points()
    return [{"controller": n, "gains": ", ".join(f"{g}={v:g}" for g, v in c.gains.items()),
             "fast path": c.jit is not None, "registered by": _by("controller", n)} for n, c in CONTROLLERS.items()]


def _variants(config: Optional[Path]) -> list[dict]:
    if config is None:  # the DE variants every family's mde accepts
        from motorde.optimisers.de_variants import VARIANTS

        return [{"variant": n, "uses K": v.uses_K, "uses best": v.uses_best, "crossover": v.crossover,
                 "registered by": _by("variant", n)} for n, v in VARIANTS.items()]
    from motorde.runner.runner import plan

    recs = []
    for point, specs in plan(config):
        seen = set()
        for s in specs:
            key = (s.algorithm["name"], s.variant["name"])
            if key in seen:
                continue
            seen.add(key)
            recs.append({"point": point.name, "algorithm": key[0], "variant": key[1],
                         **{k: v for k, v in s.variant.items() if k != "name"},
                         "runs": sum(1 for t in specs if (t.algorithm["name"], t.variant["name"]) == key)})
    return recs


def list_(
    what: str = typer.Argument(..., metavar="WHAT", help="configs, algorithms, variants, runs, families, plants "
                               "or controllers.", autocompletion=complete.what),
    target: Optional[Path] = typer.Argument(None, metavar="TARGET",
                                            help="configs: a folder (default configs/); algorithms: a family; "
                                                 "variants: a config (default: every DE variant); runs: a "
                                                 "results folder (default results/)."),
    format: str = typer.Option("text", "--format", metavar="FORMAT", help="text or json."),
) -> None:
    """List configs, algorithms, variants (of a config), stored runs, or the families, plants and
    controllers there are (motorde's own and the plugins')."""
    try:
        if what not in WHAT:
            from motorde.analysis.run_lookup import did_you_mean

            raise UserError(f"WHAT: {what!r} is not valid{did_you_mean(what, WHAT)}; allowed: {', '.join(WHAT)}")
        if format not in ("text", "json"):
            raise UserError(f"--format: {format!r} is not valid; allowed: text, json")
        if what == "configs":
            recs = _configs(target or Path("configs"))
        elif what == "algorithms":
            recs = _algorithms(str(target) if target is not None else None)
        elif what == "variants":
            recs = _variants(target)
        elif what in ("families", "plants", "controllers"):
            if target is not None:
                raise UserError(f"TARGET: {str(target)!r} is not valid; allowed: none (list {what} takes no TARGET)")
            recs = {"families": _families, "plants": _plants, "controllers": _controllers}[what]()
        else:
            from motorde.analysis.run_lookup import list_runs

            recs = list_runs(target or Path("results")).to_dict("records")
    except UserError as exc:
        print_error(err, str(exc))
        raise typer.Exit(2)
    if format == "json":
        typer.echo(json.dumps(recs, indent=2, default=str))
        return
    if not recs:
        typer.echo(f"(no {what})")
        return
    cols = list(recs[0])
    widths = {c: max(len(c), *(len(str(r.get(c, ""))) for r in recs)) for c in cols[:-1]}
    typer.echo("  ".join(c.ljust(widths[c]) for c in cols[:-1]) + "  " + cols[-1])
    for r in recs:
        typer.echo("  ".join(str(r.get(c, "")).ljust(widths[c]) for c in cols[:-1]) + "  " + str(r.get(cols[-1], "")))
