"""Size limits of a run, and checks the families share (documented in docs/reliability.md).

Apart from :mod:`motorde.runner.config`, which looks the families up, so that the families
can use them without an import cycle.
"""
from __future__ import annotations

import json
import math
from typing import Any

from motorde.core.errors import ConfigError

# Far above every shipped config (the largest has 5000 time steps and allocates a few MB per run)
# and below what overflows an int, exhausts memory or makes a single run take years.
MAX_STEPS = 1_000_000             # simulated time steps t_final / dt of one run
MAX_RUN_BYTES = 1 << 30           # estimated array memory of one run (1 GiB)
MAX_RUNS = 200_000                # runs of one `motorde run` (all sweep points)
MAX_NAME_LENGTH = 150             # characters of an experiment name (= the longest sweep point name)


def check_time_grid(dt: float, t_final: float, where: str = "plant") -> int:
    """The number of steps t_final / dt, or ConfigError when it is not finite or above MAX_STEPS."""
    steps = t_final / dt
    if not math.isfinite(steps) or steps > MAX_STEPS:
        shown = "inf" if not math.isfinite(steps) else f"{steps:.3g}"
        raise ConfigError(f"{where}.t_final", t_final, f"at most MAX_STEPS = {MAX_STEPS} time steps of "
                          f"{where}.dt = {dt:g} (t_final / dt = {shown}); raise dt or lower t_final")
    return int(round(steps))


def check_run_bytes(estimate: float, path: str, value: Any, what: str) -> None:
    """ConfigError when a run's estimated array memory is above MAX_RUN_BYTES."""
    if not math.isfinite(estimate) or estimate > MAX_RUN_BYTES:
        raise ConfigError(path, value, f"a run that allocates at most MAX_RUN_BYTES = {MAX_RUN_BYTES >> 20} MiB "
                          f"(this one needs about {estimate / 2**20:.3g} MiB for {what})")


def check_resolved_copy(path: str, given: Any, built: Any) -> None:
    """A family's resolved ``algorithms`` entry fed back as config (from resolved_config.yaml) may
    keep the keys the family derives itself (the variants it builds, its params), provided they are
    what it would build; anything else is a ConfigError naming ``path``."""
    if given is not None and json.dumps(given, sort_keys=True, default=str) != json.dumps(built, sort_keys=True, default=str):
        raise ConfigError(path, given, "the value this family derives itself (from resolved_config.yaml), "
                          "or leave the key out")
