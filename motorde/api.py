"""The Python API of motorde: run experiments, load and compare their results, extend motorde.

Everything here is re-exported from :mod:`motorde` (``motorde.run``, ``motorde.load_results``,
...). Each function is a thin, typed front to the code the CLI uses, so a notebook and
``motorde run`` compute the same runs with the same run keys. A walk-through: docs/api.md;
how to write the plugins the ``register_*`` functions take: docs/plugins.md.

The frames returned (:attr:`RunResult.frame`, :func:`load_results`) hold one row per run with
the columns of ``runs.csv`` plus ``experiment`` (the base name), ``point`` (a sweep point's
label, '' otherwise), ``base_seed`` and ``source``: what :func:`compare` needs to group runs and
pair them by seed.
"""
from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import TYPE_CHECKING, Callable, Iterable, Mapping, Sequence

if TYPE_CHECKING:  # the heavy modules load on first use, so ``import motorde`` stays light
    import pandas as pd

    from motorde.analysis.compare import Comparison
    from motorde.analysis.report import ReportResult
    from motorde.core.schema import Field
    from motorde.problems.online_window import Plant
    from motorde.runner.runner import BatchReport

# the _KIT names are loaded by the module __getattr__ below (lazily), which ruff's F822 cannot see
__all__ = ["RunResult", "run", "load_results", "summary", "compare", "report", "plot_run", "load_plugins",
           "register_family", "register_optimiser", "register_variant", "register_plant", "register_controller",
           "register_section", "Field", "Population", "evaluate_population", "update_archive", "child_survives",
           "merge", "Plant", "Controller", "from_sympy", "Section", "Table", "Figure", "save_figure", "ConfigError", "UserError"]

# what an optimiser plugin builds with (docs/plugins.md): the population type, its evaluation
# (constraint violation included), the external memory's update and Algorithm 2's selection
_KIT = {"Field": "motorde.core.schema", "Population": "motorde.core.problem",
        "evaluate_population": "motorde.core.problem", "update_archive": "motorde.optimisers.archive",
        "child_survives": "motorde.optimisers.selection", "merge": "motorde.optimisers.selection",
        "Plant": "motorde.problems.online_window", "Controller": "motorde.problems.online_window",
        "from_sympy": "motorde.problems.online_window", "Section": "motorde.analysis.report_doc",
        "Table": "motorde.analysis.tables", "Figure": "motorde.analysis.report_doc",
        "save_figure": "motorde.analysis.figures", "ConfigError": "motorde.core.errors",
        "UserError": "motorde.core.errors"}



@dataclass
class RunResult:
    """What :func:`run` did.

    frame: every finished run of the experiment (all sweep points), one row each, with the
    columns :func:`compare` needs; out_dir: the experiment's folder (a sweep: the results
    folder); executed / skipped: runs computed now / found finished; batch: the runner's full
    report (wall time, warnings, sweep points)."""

    frame: "pd.DataFrame"
    out_dir: Path
    executed: int
    skipped: int
    batch: "BatchReport"


def load_plugins(plugins: Iterable[str]) -> list[str]:
    """Import plugin modules (names or ``.py`` paths) into this process, each once, and have every
    config this process resolves name them, so its workers import them too (what ``motorde
    --plugin`` does). Returns their module names. PluginError (a UserError) names a plugin that
    fails to import or registers a name that is taken."""
    from motorde.core import plugins as _plugins

    return _plugins.request(list(plugins))


def run(config: str | Path | Mapping, *, out: str | Path | None = None, seeds: int | None = None,
        variants: Sequence[str] | None = None, jobs: int | None = None, backend: str | None = None,
        scheduler: str | None = None, readings: Sequence[str] | None = None, sets: Sequence[str] | None = None,
        plugins: Sequence[str] | None = None, force: bool = False,
        progress: Callable[[int, int, str], None] | None = None) -> RunResult:
    """Run every (sweep point, algorithm, variant, seed) of ``config`` not already finished.

    config: a YAML path or a mapping (keys as in the files, ``motorde options FAMILY`` lists them);
    out, seeds, jobs, backend, scheduler: as ``motorde run --out/--seeds/--jobs/--backend/--scheduler``;
    variants: only these variants or algorithms; readings / sets: ``--reading`` overlays and
    ``--set key=value`` overrides, applied in that order; plugins: modules to import first (added
    to the config's ``plugins:``); force: recompute finished runs; progress(done, total, label):
    called after each run. Raises UserError (ConfigError, PluginError) before anything is written
    when the config is invalid."""
    from motorde.analysis.compare import identify
    from motorde.runner.runner import run_experiment

    if plugins:
        from motorde.runner.overrides import compose

        # named in the config itself, so the workers import them and the run keys count them
        config, _ = compose(config, list(readings) if readings else None, list(sets) if sets else None)
        config["plugins"] = list(dict.fromkeys([*(config.get("plugins") or []), *plugins]))
        readings = sets = None
    batch = run_experiment(config, out=None if out is None else str(out), seeds=seeds,
                           variants=list(variants) if variants else None, jobs=jobs, force=force, backend=backend,
                           scheduler=scheduler, progress=progress, readings=list(readings) if readings else None,
                           sets=list(sets) if sets else None)
    base_seed = _base_seed(batch)
    frame = identify(batch.frame, None, base_seed, str(batch.out_dir)) if len(batch.frame) else batch.frame
    return RunResult(frame, batch.out_dir, batch.executed, batch.skipped, batch)


def _base_seed(batch: "BatchReport") -> float:
    import yaml

    for _, _, exp_dir, _ in batch.points or [(None, None, batch.out_dir, 0)]:
        path = Path(exp_dir) / "resolved_config.yaml"
        if path.is_file():
            return (yaml.safe_load(path.read_text()) or {}).get("base_seed", float("nan"))
    return float("nan")


def load_results(results: str | Path | Sequence[str | Path]) -> "pd.DataFrame":
    """Every run under one or more results folders (each holding ``<experiment>/runs.csv``), one
    frame with ``experiment``, ``point``, ``base_seed`` and ``source`` added. Repairs (duplicate
    rows, unreadable files) are warned about. UserError when a folder holds no runs."""
    import warnings as _warnings

    from motorde.analysis.compare import load_runs

    dirs = [Path(results)] if isinstance(results, (str, Path)) else [Path(r) for r in results]
    frame, notes = load_runs(dirs)
    for note in notes:
        _warnings.warn(note, stacklevel=2)
    return frame


def summary(frame: "pd.DataFrame", metric: str = "mean_abs_error",
            by: Sequence[str] = ("experiment", "point", "algorithm", "variant")) -> "pd.DataFrame":
    """Per group of ``by`` (the columns present): runs, median, IQR, mean, std, min and max of
    ``metric`` (a numeric column of the frame; non-finite values count as missing)."""
    import numpy as np
    import pandas as pd

    from motorde.core.errors import UserError, did_you_mean

    if metric not in frame.columns:
        raise UserError(f"metric: {metric!r} is not a column{did_you_mean(metric, list(frame.columns))}")
    cols = [c for c in by if c in frame.columns]
    x = pd.to_numeric(frame[metric].replace({"inf": np.inf, "-inf": -np.inf}), errors="coerce")
    df = frame.assign(_m=x.where(np.isfinite(x)))
    g = df.groupby(cols, sort=False, dropna=False)["_m"] if cols else df.groupby(lambda _: 0)["_m"]
    out = g.agg(runs="size", median="median", q1=lambda v: v.quantile(0.25), q3=lambda v: v.quantile(0.75),
                mean="mean", std="std", min="min", max="max").reset_index()
    out.insert(len(cols) + 1, "iqr", out.pop("q3") - out.pop("q1"))
    return out


def compare(frame: "pd.DataFrame", metric: str = "mean_abs_error", by: str = "auto", *,
            higher_is_better: bool = False, alpha: float = 0.05, posthoc: str = "nemenyi", test: str = "auto",
            n_boot: int = 2000, experiments: Sequence[str] | None = None, algorithms: Sequence[str] | None = None,
            variants: Sequence[str] | None = None, points: Sequence[str] | None = None) -> "Comparison":
    """``motorde compare`` on a frame (from :func:`run` or :func:`load_results`): groups ``by``
    experiment, variant or point (comma-separated to combine; auto chooses), inside each stratum;
    paired tests by seed with Holm's correction, A12 and Cliff's delta, Friedman with ``posthoc``.
    The filters keep only the named experiments, algorithms, variants or sweep points. Returns the
    comparison; ``.summary`` and ``.pairwise`` hold its numbers."""
    from motorde.analysis import compare as cmp

    df = cmp.select(frame, metric, experiments, algorithms, variants, points)
    return cmp.compare(df, metric=metric, by=by, lower_is_better=not higher_is_better, alpha=alpha,
                       posthoc=posthoc, n_boot=n_boot, test=test)


def report(results: str | Path, out: str | Path | None = None, *, figures: bool = True,
           n_boot: int = 2000) -> "ReportResult":
    """``motorde stats``: the report of a results folder (REPORT.md, index.html, tables, figures)
    into ``out`` (default ``<results>/report``)."""
    from motorde.analysis.report import build_report

    return build_report(Path(results), None if out is None else Path(out), n_boot=n_boot, figures=figures)


def plot_run(results: str | Path, run_id: str | None = None, *, experiment: str | None = None,
             variant: str | None = None, seed: int | None = None, out: str | Path | None = None,
             t: float | None = None) -> list[Path]:
    """``motorde plot``: the figures of one stored run (by ``run_id``, or ``experiment``, ``variant``
    and ``seed``) into ``out`` (default ``<results>/plots``); returns the files written. A DC-motor
    run gets the paper's panels (and the front at time ``t``); a run of any other family one figure
    per stored array."""
    from motorde.analysis import runplots
    from motorde.analysis.run_lookup import find_run

    found = find_run(Path(results), run_id=run_id, experiment=experiment, variant=variant, seed=seed)
    return runplots.plot_run(found, Path(out) if out is not None else Path(results) / "plots", t=t)


# --- extending motorde (docs/plugins.md) ---------------------------------------------------------

def register_family(name: str, module: ModuleType | str) -> None:
    """Add experiment family ``name``: a module (or its dotted name) with SCHEMA, resolve_algorithms,
    check, deterministic and execute (docs/plugins.md, "A family")."""
    from motorde.families import register_family as _register

    _register(name, module)


def register_optimiser(name: str, settings_cls: type, optimise: Callable,
                       params_schema: Mapping[str, "Field"] | None = None) -> None:
    """Add an on-line optimiser for the DC-motor and generic on-line families: ``optimise(problem,
    pop, archive, rng, settings) -> (pop, archive)`` runs one window's generations; ``settings_cls``
    is a dataclass with NP, G_max, violation_measure, engine and one field per ``params_schema``
    key (docs/plugins.md, "An on-line optimiser")."""
    from motorde.optimisers.registry import register_optimiser as _register

    _register(name, settings_cls, optimise, dict(params_schema or {}))


def register_variant(name: str, mutate: Callable, n_indices: int, crossover: str = "bin", *,
                     uses_best: bool = False, uses_K: bool = False, uses_order: bool = False) -> None:
    """Add a DE variant for algorithm mde (numpy engine): ``mutate(X, R, best, order, F, K) -> V``
    (docs/plugins.md, "A DE variant")."""
    from motorde.optimisers.de_variants import register_variant as _register

    _register(name, mutate, n_indices, crossover, uses_best, uses_K, uses_order)


def register_plant(name: str, plant: "Plant") -> None:
    """Add a plant for the generic on-line family (``family: online``): a
    :class:`motorde.problems.online_window.Plant` (build one by hand or with ``from_sympy``), checked
    on registration: shapes, and the Jacobians against finite differences (docs/plugins.md, "A plant")."""
    from motorde.problems.online_window import register_plant as _register

    _register(name, plant)


def register_controller(name: str, law: Callable, *, gains: Mapping[str, float] | None = None,
                        jit: Callable | None = None) -> None:
    """Add a control law ``u = law(t, x, r, P, gains)`` for the generic on-line family: the control
    (N,) of each parameter estimate P (N, n_p) in the measured state x, for reference value r;
    ``gains`` {name: default}; ``jit`` its one-candidate numba twin (docs/plugins.md, "A controller")."""
    from motorde.problems.online_window import register_controller as _register

    _register(name, law, gains=dict(gains or {}), jit=jit)


def register_section(name: str, build: Callable[..., object]) -> None:
    """Add a report section for ``motorde stats``: ``build(experiments, figures) -> Section |
    list[Section] | None``, with ``experiments`` {name: Experiment} (runs, config, family,
    load_arrays) and ``figures`` the folder for its figures; a Section holds text, Tables and
    Figures (docs/plugins.md, "A report section")."""
    from motorde.analysis.sections import register_section as _register

    _register(name, build)


def __getattr__(name: str):
    if name in _KIT:
        import importlib

        return getattr(importlib.import_module(_KIT[name]), "save" if name == "save_figure" else name)
    raise AttributeError(f"module 'motorde.api' has no attribute {name!r}")
