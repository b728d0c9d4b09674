"""Each window's front is kept in the per-run arrays (window_front_J, split by window_n_front), the
same from both engines; the last window's is the run's final front."""
import numpy as np
import pytest

from motorde.families.dc_motor import loop as dc_motor
from motorde.runner.config import resolve_config

RAW = {"experiment": "wf", "plant": {"t_final": 0.2}, "optimiser": {"NP": 8, "G_max": 3},
       "algorithms": [{"name": "mde", "variants": [{"name": "current-to-rand/1", "F": 0.5, "K": 0.4}]}]}


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_fronts_per_window(engine):
    cfg = resolve_config({**RAW, "optimiser": {**RAW["optimiser"], "engine": engine}})
    res = dc_motor.closed_loop(cfg, "mde", cfg["algorithms"][0]["variants"][0], 0, cfg["base_seed"])
    a = res.arrays
    counts = a["window_n_front"].astype(int)
    assert a["window_front_J"].dtype == np.float32 and a["window_front_J"].shape == (counts.sum(), 2)
    assert len(counts) == len(a["window_t"]) and counts.max() >= 2  # (a window may have no feasible point)
    last = a["window_front_J"][len(a["window_front_J"]) - counts[-1]:]
    np.testing.assert_array_equal(last, a["front_J"].astype(np.float32))


def test_engines_store_the_same_fronts():
    out = {}
    for engine in ("numpy", "numba"):
        cfg = resolve_config({**RAW, "optimiser": {**RAW["optimiser"], "engine": engine}})
        out[engine] = dc_motor.closed_loop(cfg, "mde", cfg["algorithms"][0]["variants"][0], 0, cfg["base_seed"]).arrays
    np.testing.assert_array_equal(out["numpy"]["window_n_front"], out["numba"]["window_n_front"])
    np.testing.assert_allclose(out["numpy"]["window_front_J"], out["numba"]["window_front_J"], rtol=1e-6)
