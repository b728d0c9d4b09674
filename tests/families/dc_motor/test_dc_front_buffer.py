"""Every window's front is kept by the compiled loop however large the memory grows: with a small
NP and many generations the uncapped memory holds far more than 4 NP members (the kernel's first
guess of the buffer), and the numba run must still equal the numpy reference."""
from __future__ import annotations

import numpy as np

from motorde.runner.config import resolve_config
from motorde.families.dc_motor.loop import closed_loop
from tests.helpers import small_raw


def test_fronts_larger_than_four_np_are_kept_and_equal_the_reference():
    runs = {}
    for engine in ("numpy", "numba"):
        raw = small_raw("fb", seeds=1, t_final=0.2, G_max=100, oracle=False,
                        optimiser={"engine": engine, "NP": 4, "G_max": 100})
        cfg = resolve_config(raw)
        runs[engine] = closed_loop(cfg, "mde", cfg["algorithms"][0]["variants"][0], 0, cfg["base_seed"])
    ref, fast = runs["numpy"].arrays, runs["numba"].arrays
    n_win = len(ref["window_n_front"])
    # the case this test is about: the fronts of the run overflow n_win * 4 NP rows
    assert ref["window_n_front"].sum() > n_win * 4 * 4
    np.testing.assert_array_equal(fast["window_n_front"], ref["window_n_front"])
    np.testing.assert_array_equal(fast["window_front_J"], ref["window_front_J"])
