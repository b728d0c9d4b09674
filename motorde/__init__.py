"""motorde: reproduction of evolutionary multi-objective mechatronic design papers, and a tool for
on-line tuning of any plant (docs/api.md for the Python API, docs/plugins.md to extend it)."""
from motorde.core.machine import pin_blas_core as _pin_blas_core

# before anything imports numpy, which loads OpenBLAS and fixes its kernels (core/machine.py)
_pin_blas_core()

__version__ = "0.1.0"

# the API (motorde/api.py) loads on first use, so ``import motorde`` stays light
_API = ("RunResult", "run", "load_results", "summary", "compare", "report", "plot_run", "load_plugins",
        "register_family", "register_optimiser", "register_variant", "register_plant", "register_controller",
        "register_section", "Field", "Population", "evaluate_population", "update_archive", "child_survives",
        "merge", "Plant", "Controller", "from_sympy", "Section", "Table", "Figure", "save_figure", "ConfigError",
        "UserError")

__all__ = ["run_experiment", "__version__", *_API]


def run_experiment(config, **kwargs):
    """Run an experiment config (path or mapping); see :func:`motorde.runner.runner.run_experiment`
    (and :func:`motorde.run`, the typed front)."""
    from motorde.runner.runner import run_experiment as _run

    return _run(config, **kwargs)


def __getattr__(name: str):
    if name in _API:
        from motorde import api

        return getattr(api, name)
    raise AttributeError(f"module 'motorde' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_API))
