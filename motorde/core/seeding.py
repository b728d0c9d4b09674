"""Seeds that depend on a run's identity, never on the order runs execute in.

Run ``i`` of *every* experiment and variant draws from the same ``SeedSequence`` child
``(base_seed, spawn_key=(i,))``: common random numbers, so the papers' paired tests compare
runs that started alike.  Inside a run, independent streams (optimiser, measurement noise)
are spawned from that child by a fixed stream index.
"""
from __future__ import annotations

import numpy as np

STREAM_OPTIMISER = 0
STREAM_NOISE = 1
STREAM_INIT = 2


def run_seed_sequence(base_seed: int, run_index: int) -> np.random.SeedSequence:
    return np.random.SeedSequence(entropy=int(base_seed), spawn_key=(int(run_index),))


def run_generator(base_seed: int, run_index: int, stream: int = STREAM_OPTIMISER) -> np.random.Generator:
    """The Generator of stream ``stream`` of run ``run_index`` (PCG64)."""
    ss = run_seed_sequence(base_seed, run_index)
    child = np.random.SeedSequence(entropy=ss.entropy, spawn_key=ss.spawn_key + (int(stream),))
    return np.random.Generator(np.random.PCG64(child))
