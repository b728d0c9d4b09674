"""Executing runs over joblib backends. Results never depend on the backend or worker count:
each run seeds itself from its identity (see :mod:`motorde.core.seeding`)."""
from __future__ import annotations

from typing import Callable, Iterator

from joblib import Parallel, delayed, parallel_config

from motorde.core.errors import UserError


def map_runs(fn: Callable, cfg: dict, specs: list, exp_dir: str, provenance: dict) -> Iterator[dict]:
    """Yield ``fn(cfg, spec, exp_dir, provenance)`` for every spec, in completion order."""
    jobs, backend = cfg["jobs"], cfg["backend"]
    if backend == "sequential" or (jobs == 1 and backend != "dask"):
        for spec in specs:
            yield fn(cfg, spec, exp_dir, provenance)
        return
    if backend == "dask":
        try:
            from dask.distributed import Client
        except ImportError:
            raise UserError("backend dask: dask[distributed] is not installed; pip install 'motorde[dask]'") from None
        if not cfg["scheduler"]:
            raise UserError("scheduler: None is not valid for backend dask; allowed: a scheduler address such as tcp://host:8786")
        with Client(cfg["scheduler"]), parallel_config(backend="dask"):
            yield from Parallel(n_jobs=jobs if jobs > 0 else -1, return_as="generator_unordered")(
                delayed(fn)(cfg, s, exp_dir, provenance) for s in specs)
        return
    with parallel_config(backend=backend):
        yield from Parallel(n_jobs=jobs, return_as="generator_unordered")(
            delayed(fn)(cfg, s, exp_dir, provenance) for s in specs)
