"""Executing runs over joblib backends. Results never depend on the backend or worker count:
each run seeds itself from its identity (see :mod:`motorde.core.seeding`).

Workers only *compute*; they return the result row and the arrays (as npz bytes), and the
calling process writes them (see :mod:`motorde.runner.store`). So a Dask cluster needs no
shared filesystem, and whatever is on disk was written by one process under its own locks.
"""
from __future__ import annotations

import contextlib
from typing import Callable, Iterable, Iterator

from motorde.core.errors import UserError


def check_backend(cfg: dict) -> None:
    """Raise UserError if the configured backend cannot run here (before anything is written)."""
    if cfg["backend"] == "dask":
        try:
            import distributed  # noqa: F401
        except ImportError:
            raise UserError("backend: 'dask' is not available: dask[distributed] is not installed; "
                            "pip install 'motorde[dask]'") from None


@contextlib.contextmanager
def backend_session(cfg: dict) -> Iterator[None]:
    """Open what the backend needs for the whole batch (a Dask client); UserError if it cannot."""
    if cfg["backend"] != "dask":
        yield
        return
    check_backend(cfg)
    from distributed import Client

    try:
        client = Client(cfg["scheduler"], timeout=f"{cfg.get('scheduler_timeout', 5.0)}s", set_as_default=True)
    except Exception as exc:  # noqa: BLE001 - whatever answers (or not) at that address, it is no scheduler
        first = str(exc).splitlines()[0] if str(exc) else "no answer"
        raise UserError(f"scheduler: cannot connect to {cfg['scheduler']!r} within "
                        f"{cfg.get('scheduler_timeout', 5.0):g} s (scheduler_timeout; {type(exc).__name__}: "
                        f"{first[:160]})") from None
    from joblib import parallel_config

    try:
        _upload_plugins(client, cfg)
        with parallel_config(backend="dask"):
            yield
    finally:
        client.close()


def _upload_plugins(client, cfg: dict) -> None:
    """Send each single-file plugin of ``cfg`` to every Dask worker (which puts it on its path),
    so a worker on another machine imports the same file; an installed plugin must be installed
    on the workers as well (docs/plugins.md)."""
    from motorde.core import plugins

    for spec in cfg.get("plugins", []):
        path = plugins.source_file(plugins.module_name(spec))
        if path is not None:
            try:
                client.upload_file(path, load=False)
            except TypeError:  # distributed before 2023.4 has no load=
                client.upload_file(path)


def runs_in_process(cfg: dict) -> bool:
    """Whether :func:`map_tasks` computes the runs in this process, one after another."""
    return cfg["backend"] == "sequential" or (cfg["jobs"] == 1 and cfg["backend"] != "dask")


def map_tasks(fn: Callable, tasks: Iterable[tuple], cfg: dict) -> Iterator:
    """Yield ``fn(*args)`` for every ``args`` of ``tasks`` (consumed lazily), in completion order.

    Must be called inside :func:`backend_session` for backend dask.
    """
    jobs, backend = cfg["jobs"], cfg["backend"]
    if runs_in_process(cfg):
        for args in tasks:
            yield fn(*args)
        return
    from joblib import Parallel, delayed, parallel_config  # not for one job in this process

    calls = (delayed(fn)(*args) for args in tasks)
    if backend == "dask":  # the cluster's thread count decides; joblib ignores n_jobs here
        yield from Parallel(n_jobs=-1, return_as="generator_unordered", pre_dispatch="2*n_jobs")(calls)
        return
    with parallel_config(backend=backend):
        yield from Parallel(n_jobs=jobs, return_as="generator_unordered", pre_dispatch="2*n_jobs")(calls)
