"""motorde.core.seeding: run i's streams are fixed by (base_seed, i, stream) alone, and distinct.

The first draws are pinned: they are numpy's PCG64 from SeedSequence(base_seed, spawn_key=(i,
stream)), the same on every machine, and every committed result depends on them (a run i seeded
from i + 1, or the noise drawn from the optimiser's stream, used to pass every test)."""
from __future__ import annotations

import numpy as np
import pytest

from motorde.core.seeding import STREAM_INIT, STREAM_NOISE, STREAM_OPTIMISER, run_generator, run_seed_sequence

BASE = 20171029  # the configs' base_seed
PINNED = {  # (run, stream): the first four integers(0, 2**32)
    (0, STREAM_OPTIMISER): [2923992711, 2819084216, 4127747307, 2216412340],
    (1, STREAM_OPTIMISER): [3543806302, 3125890276, 738919399, 2554392876],
    (29, STREAM_OPTIMISER): [2473962502, 1706849901, 959041576, 2220396975],
    (0, STREAM_NOISE): [1388751905, 3785686298, 1612196542, 1843918583],
    (0, STREAM_INIT): [2485775719, 148143975, 725273456, 879516091],
}


@pytest.mark.parametrize("run, stream", list(PINNED))
def test_first_draws_are_pinned(run, stream):
    assert run_generator(BASE, run, stream).integers(0, 2 ** 32, 4).tolist() == PINNED[run, stream]


def test_a_stream_is_the_seed_sequence_of_run_and_stream():
    for run, stream in PINNED:
        ref = np.random.Generator(np.random.PCG64(np.random.SeedSequence(BASE, spawn_key=(run, stream))))
        assert run_generator(BASE, run, stream).integers(0, 2 ** 32, 4).tolist() == ref.integers(0, 2 ** 32, 4).tolist()
    assert run_seed_sequence(BASE, 7).spawn_key == (7,) and run_seed_sequence(BASE, 7).entropy == BASE
    assert STREAM_OPTIMISER == 0  # run_generator's default stream
    assert run_generator(BASE, 3).random() == run_generator(BASE, 3, STREAM_OPTIMISER).random()


def test_streams_and_runs_are_distinct_and_uncorrelated():
    n = 20_000
    draws = {(r, s): run_generator(BASE, r, s).standard_normal(n) for r in (0, 1) for s in (0, 1, 2)}
    keys = list(draws)
    for i, a in enumerate(keys):
        for b in keys[i + 1:]:
            assert not np.array_equal(draws[a][:8], draws[b][:8]), (a, b)
            r = np.corrcoef(draws[a], draws[b])[0, 1]
            assert abs(r) < 4 / np.sqrt(n), (a, b, r)  # 4 sigma of the sample correlation of independent draws
    # a run's streams do not depend on the base seed's other runs, nor on the order they are made
    assert run_generator(BASE, 1, 1).random() == run_generator(BASE, 1, 1).random()
    assert run_generator(BASE + 1, 0).integers(0, 2 ** 32) != PINNED[0, STREAM_OPTIMISER][0]
