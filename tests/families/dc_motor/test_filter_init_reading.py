"""filter.init (reading note 8) in the closed loop: where DC eq. 28's state starts.

``first``: the filter starts at the first optimised p_bar, so the first applied vector is the raw
choice itself; ``zero``: it starts from the p_bar = 0 of Algorithm 1 line 1, so the first applied
vector is alpha * raw. From then on both blend: applied[k+1] = alpha raw[k+1] + (1 - alpha) applied[k].
"""
import numpy as np
import pytest

from motorde.core.schema import resolve
from motorde.families.dc_motor import loop as dc_motor


@pytest.mark.parametrize("init", ["first", "zero"])
def test_first_applied_vector(init):
    cfg = resolve(dc_motor.SCHEMA, {"plant": {"t_final": 0.11}, "optimiser": {"NP": 6, "G_max": 2, "engine": "numpy"},
                                    "filter": {"init": init, "alpha": 0.25}})
    r = dc_motor.closed_loop(cfg, "mde", {"name": "rand/1/bin", "F": 0.5, "K": 0.0}, 0, 1)
    a, raw, k0 = r.arrays["p_applied"], r.arrays["p_raw"], 11
    np.testing.assert_allclose(a[k0], raw[k0] if init == "first" else 0.25 * raw[k0], rtol=1e-15)
    np.testing.assert_allclose(a[k0 + 1], 0.25 * raw[k0 + 1] + 0.75 * a[k0], rtol=1e-15)
