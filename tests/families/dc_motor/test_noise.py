"""Measurement noise (plant.noise_std): off by default, Gaussian per state, seeded per run."""
from __future__ import annotations

import numpy as np
import pytest

from motorde.families.dc_motor import loop as dc_motor
from motorde.runner.config import resolve_config
from motorde.runner.runner import expand

STD = [0.0, 0.05, 0.002]


def _oracle(seed: int, noise=None, t_final: float = 0.5):
    raw = {"experiment": "n", "plant": {"t_final": t_final}, "algorithms": ["oracle"]}
    if noise is not None:
        raw["plant"]["noise_std"] = noise
    cfg = resolve_config(raw)
    return cfg, dc_motor.closed_loop(cfg, "oracle", None, seed, cfg["base_seed"])


def test_default_is_off_and_measurements_equal_states():
    cfg, res = _oracle(0)
    assert cfg["plant"]["noise_std"] == [0.0, 0.0, 0.0]
    np.testing.assert_array_equal(res.arrays["y"], res.arrays["x"])


def test_noise_has_the_configured_std_per_state():
    _, res = _oracle(0, STD)
    e = res.arrays["y"] - res.arrays["x"]
    np.testing.assert_array_equal(e[:, 0], 0.0)  # a zero std leaves that state exact
    assert 0.8 * STD[1] < e[:, 1].std() < 1.2 * STD[1]
    assert 0.8 * STD[2] < e[:, 2].std() < 1.2 * STD[2]
    assert abs(e[:, 1].mean()) < 3 * STD[1] / np.sqrt(len(e))


def test_noise_is_seeded_per_run():
    _, a = _oracle(3, STD, t_final=0.2)
    _, b = _oracle(3, STD, t_final=0.2)
    _, c = _oracle(4, STD, t_final=0.2)
    np.testing.assert_array_equal(a.arrays["y"], b.arrays["y"])
    assert not np.array_equal(a.arrays["y"], c.arrays["y"])


def test_noise_reaches_the_controller():
    _, clean = _oracle(0)
    _, noisy = _oracle(0, [0.0, 0.05, 0.0])
    assert noisy.row["mean_abs_error"] > clean.row["mean_abs_error"]


def test_oracle_runs_every_seed_only_with_noise():
    base = {"experiment": "n", "seeds": 4, "algorithms": ["oracle"]}
    assert len(expand(resolve_config(base))) == 1
    assert len(expand(resolve_config({**base, "plant": {"noise_std": STD}}))) == 4


def test_noise_changes_the_run_key():
    base = {"experiment": "n", "algorithms": ["oracle"], "plant": {"noise_std": STD}}
    clean = {"experiment": "n", "algorithms": ["oracle"]}
    explicit_zero = {"experiment": "n", "algorithms": ["oracle"], "plant": {"noise_std": [0, 0, 0]}}
    k = lambda raw: expand(resolve_config(raw))[0].key  # noqa: E731
    assert k(base) != k(clean) and k(explicit_zero) == k(clean)


@pytest.mark.parametrize("engine", ["numpy", "numba"])
def test_the_noise_is_run_i_own_noise_stream(engine):
    """Through the runner, the noise a stored run of seed i saw is run_generator(base_seed, i,
    STREAM_NOISE)'s standard normals, scaled per state: not another run's (i + 1), not the
    optimiser's stream."""
    import io

    from motorde.core.seeding import STREAM_NOISE, STREAM_OPTIMISER, run_generator
    from motorde.runner.runner import compute_run

    raw = {"experiment": "n", "seeds": 4, "plant": {"t_final": 0.1, "noise_std": STD},
           "optimiser": {"engine": engine}, "algorithms": ["oracle"]}
    cfg = resolve_config(raw)
    spec = next(s for s in expand(cfg) if s.seed == 3)
    _, row, npz = compute_run(cfg, spec, {})
    with np.load(io.BytesIO(npz)) as z:
        y, x = z["y"], z["x"]
    seen = (y - x)[:, 1:] / np.asarray(STD[1:])
    drawn = run_generator(cfg["base_seed"], 3, STREAM_NOISE).standard_normal(y.shape)[:, 1:]
    np.testing.assert_allclose(seen, drawn, rtol=0, atol=1e-9)  # y - x loses a few bits of x (~50 rad/s)
    for other in (run_generator(cfg["base_seed"], 4, STREAM_NOISE), run_generator(cfg["base_seed"], 3, STREAM_OPTIMISER)):
        assert not np.allclose(seen, other.standard_normal(y.shape)[:, 1:], atol=1e-3)
