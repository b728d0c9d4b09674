"""Shell-completion values (`motorde --install-completion`): variants, algorithms, configs, reading
overlays, experiments and run ids of the results folder on the command line, and every fixed
choice (list WHAT, --by, --format, families). Each function is cheap: it reads folder names and
runs.csv columns, never the runs' arrays."""
from __future__ import annotations

import csv
from pathlib import Path

import typer

WHAT = ("configs", "algorithms", "variants", "runs", "families", "plants", "controllers")
BY = ("auto", "experiment", "variant", "point")


def _starting(values, incomplete: str) -> list[str]:
    return [v for v in dict.fromkeys(values) if str(v).startswith(incomplete or "")]


def _results(ctx: typer.Context) -> Path:
    """The RESULTS folder typed on the line (click stops parsing at the option being completed, so
    ctx.params may hold only the default), else the one parsed, else results/."""
    typed = next((w for w in _typed_words()[2:] if not w.startswith("-") and Path(w).is_dir()), None)
    if typed:
        return Path(typed)
    value = (ctx.params or {}).get("results") or (ctx.params or {}).get("target")
    if isinstance(value, (list, tuple)):
        value = value[0] if value else None
    return Path(value) if value else Path("results")


def _experiment_dirs(results: Path) -> list[Path]:
    try:
        return sorted(p for p in results.iterdir() if (p / "runs.csv").is_file())
    except OSError:
        return []


def _rows(path: Path, limit: int = 20000):
    try:
        with path.open(newline="", encoding="utf-8") as fh:
            for i, row in enumerate(csv.DictReader(fh)):
                if i >= limit:
                    return
                yield row
    except (OSError, csv.Error, UnicodeDecodeError):
        return


def _typed_config() -> str | None:
    """The CONFIG typed on the line being completed: click stops parsing at the option whose value
    is asked for, so ``run CONFIG --variant <TAB>`` leaves CONFIG out of ctx.params; the shells'
    completion scripts pass the whole line in COMP_WORDS."""
    return next((w for w in _typed_words()[1:] if w.endswith((".yaml", ".yml")) and Path(w).is_file()), None)


def _typed_words() -> list[str]:
    import os
    import shlex

    try:
        return shlex.split(os.environ.get("COMP_WORDS", ""))
    except ValueError:
        return []


def variants(ctx: typer.Context, incomplete: str) -> list[str]:
    """Every DE variant and algorithm name, and the variants stored in the results folder."""
    from motorde.optimisers.de_variants import VARIANTS

    config = (ctx.params or {}).get("config") or _typed_config()
    if config:  # `run CONFIG --variant`: what that config runs
        try:
            from motorde.runner.overrides import load_with_base

            names = []
            for alg in load_with_base(Path(config)).get("algorithms", []) or []:
                alg = {"name": alg} if isinstance(alg, str) else alg
                names.append(str(alg.get("name")))
                names += [str(v.get("name") if isinstance(v, dict) else v) for v in alg.get("variants", []) or []]
            return _starting([n for n in names if n], incomplete)
        except Exception:  # noqa: BLE001 - a config that does not load completes like any other command
            pass
    names = list(VARIANTS) + ["mde", "oracle", "nominal", "nsga2", "pso", "goal_attainment"]
    for d in _experiment_dirs(_results(ctx))[:50]:
        names += [r.get("variant", "") for r in _rows(d / "runs.csv", 2000)]
    return _starting([n for n in names if n], incomplete)


def algorithms(incomplete: str) -> list[str]:
    return _starting(["mde", "oracle", "nominal", "nsga2", "pso", "goal_attainment"], incomplete)


def configs(incomplete: str) -> list[str]:
    """configs/**/*.yaml (the paths as typed from the repository's root)."""
    found = [p.as_posix() for p in sorted(Path("configs").rglob("*.yaml"))] if Path("configs").is_dir() else []
    return _starting(found, incomplete)


def readings(incomplete: str) -> list[str]:
    folder = Path("configs") / "readings"
    names = [p.stem for p in sorted(folder.glob("*.yaml")) if p.stem != "study"] if folder.is_dir() else []
    return _starting(names, incomplete)


def experiments(ctx: typer.Context, incomplete: str) -> list[str]:
    """The experiments of the results folder, and each sweep's name (which means all its points)."""
    names = [d.name for d in _experiment_dirs(_results(ctx))]
    sweeps = [n.split("__")[0] for n in names if "__" in n]
    return _starting(sweeps + names, incomplete)


def run_ids(ctx: typer.Context, incomplete: str) -> list[str]:
    """EXPERIMENT/RUN_ID of every stored run (without its key part, which any unique prefix may drop)."""
    out = []
    for d in _experiment_dirs(_results(ctx)):
        for r in _rows(d / "runs.csv"):
            try:
                out.append(f"{d.name}/{r['algorithm']}__{str(r['variant']).replace('/', '-')}__s{int(float(r['seed'])):03d}")
            except (KeyError, ValueError):
                continue
    return _starting(out, incomplete)


def what(incomplete: str) -> list[str]:
    return _starting(WHAT, incomplete)


def by(incomplete: str) -> list[str]:
    return _starting(BY, incomplete)


def families(incomplete: str) -> list[str]:
    from motorde.families import FAMILY_MODULES

    return _starting(FAMILY_MODULES, incomplete)


def formats(incomplete: str) -> list[str]:
    return _starting(("text", "json", "md"), incomplete)


def tests(incomplete: str) -> list[str]:
    return _starting(("auto", "nonparametric", "parametric"), incomplete)
