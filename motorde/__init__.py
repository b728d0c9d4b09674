"""motorde: reproduction of evolutionary multi-objective mechatronic design papers."""
__version__ = "0.1.0"

__all__ = ["run_experiment", "__version__"]


def run_experiment(config, **kwargs):
    """Run an experiment config (path or mapping); see :func:`motorde.experiments.runner.run_experiment`."""
    from motorde.experiments.runner import run_experiment as _run

    return _run(config, **kwargs)
