"""memory.seed_previous (reading note 8, issue 11): what the closed loop hands ``solve_window``.

Without the memory each window is seeded with the previous p_bar: the filtered (applied) one,
the raw choice, or nothing (none). With the DC eq. 28 filter at alpha = 0.5 the applied and raw
vectors differ wherever a window's choice is not the filter state, so each reading is told apart
from the others.
"""
import numpy as np
import pytest

from motorde.core.schema import resolve
from motorde.families.dc_motor import loop as dc_motor
from motorde.families.dc_motor import online


@pytest.mark.parametrize("reading", ["filtered", "raw", "none"])
def test_each_window_is_seeded_as_the_reading_says(reading, monkeypatch):
    seen = []

    def recording(problem, optimise, memory, previous, rng, s):
        seen.append(None if previous is None else previous.copy())
        return online.solve_window(problem, optimise, memory, previous, rng, s)

    monkeypatch.setattr(dc_motor, "solve_window", recording)
    cfg = resolve(dc_motor.SCHEMA, {"plant": {"t_final": 0.11}, "optimiser": {"NP": 6, "G_max": 2, "engine": "numpy"},
                                    "memory": {"enabled": False, "seed_previous": reading},
                                    "decision": {"set": "population"}})
    r = dc_motor.closed_loop(cfg, "mde", {"name": "rand/1/bin", "F": 0.5, "K": 0.0}, 0, 1)
    nw = 10
    applied, raw = r.arrays["p_applied"], r.arrays["p_raw"]
    assert len(seen) == 12
    for i, prev in enumerate(seen):
        k = nw + i
        if reading == "none":
            assert prev is None
        else:
            assert np.array_equal(prev, (applied if reading == "filtered" else raw)[k])
    # the readings really differ at some of these windows (where the choice is not the filter state)
    assert any(not np.array_equal(applied[nw + i], raw[nw + i]) for i in range(1, len(seen)))
