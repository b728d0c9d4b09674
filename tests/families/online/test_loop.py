"""The closed loop of ``family: online`` (families/online/loop.py): the DC motor as one of its
instances (plant dc_motor, controller dc_inverse_dynamics) gives the DC-motor family's numpy
reference run to the bit, row and arrays, for MDE, NSGA-II, PSO and the baselines, with and
without measurement noise."""
from __future__ import annotations

import numpy as np
import pytest

from motorde.families.dc_motor import family as dc_family
from motorde.families.online import family as online_family
from motorde.runner.runner import plan

ALL = [{"name": "mde", "variants": [{"name": "current-to-rand/1", "F": 0.5, "K": 0.4}]}, "nsga2", "pso", "oracle",
       "nominal"]
MDE = [{"name": "mde", "variants": [{"name": "rand/1/bin", "F": 0.5}]}, "nominal"]


def dc_config(noise_std, algorithms):
    raw = {"experiment": "dc_ref", "seeds": 2, "plant": {"t_final": 0.2, "noise_std": noise_std},
           "optimiser": {"engine": "numpy", "NP": 8, "G_max": 3}, "algorithms": algorithms}
    point, specs = plan(raw)[0]
    return point.cfg, specs


def as_online(dc: dict, algorithms) -> dict:
    """The same experiment as ``family: online``: every setting of the DC config, by its generic name."""
    pl, ct, wn = dc["plant"], dc["controller"], dc["window"]
    raw = {"experiment": "dc_generic", "family": "online", "seeds": dc["seeds"], "base_seed": dc["base_seed"],
           "plant": {"name": "dc_motor", "dt": pl["dt"], "t_final": pl["t_final"], "x0": pl["x0"],
                     "u_initial": pl["u_initial"], "clip_u": pl["clip_u"], "noise_std": pl["noise_std"]},
           "controller": {"name": "dc_inverse_dynamics", "gains": {"kp": ct["kp"], "kd": ct["kd"]},
                          "u_min": ct["u_min"], "u_max": ct["u_max"]},
           "reference": {"kind": "constant", "value": ct["w_ref"]},
           "window": {"dw": wn["dw"], "quadrature": wn["quadrature"]},
           "bounds": dc["bounds"], "optimiser": dc["optimiser"], "memory": dc["memory"], "decision": dc["decision"],
           "filter": dc["filter"],
           "metrics": {k: dc["metrics"][k] for k in ("t_start", "diverge_abs_error")},
           "algorithms": algorithms}
    point, specs = plan(raw)[0]
    return point.cfg, specs


@pytest.mark.parametrize("noise_std, algorithms", [([0.0, 0.0, 0.0], ALL), ([0.0, 0.5, 0.02], MDE)],
                         ids=["noiseless", "noisy"])
def test_the_dc_motor_instance_is_the_dc_reference_to_the_bit(noise_std, algorithms):
    dc_cfg, dc_specs = dc_config(noise_std, algorithms)
    gen_cfg, gen_specs = as_online(dc_cfg, algorithms)
    assert [(s.algorithm["name"], s.variant["name"], s.seed) for s in gen_specs] == \
        [(s.algorithm["name"], s.variant["name"], s.seed) for s in dc_specs]
    errors = {}
    for a, b in zip(dc_specs, gen_specs):
        row_a, arr_a = dc_family.execute(dc_cfg, a.algorithm, a.variant, a.seed)
        row_b, arr_b = online_family.execute(gen_cfg, b.algorithm, b.variant, b.seed)
        label = f"{a.algorithm['name']} {a.variant['name']} seed {a.seed}"
        assert set(row_a) <= set(row_b), label
        for k in row_a:
            if k != "wall_seconds":
                assert row_a[k] == row_b[k] or (row_a[k] != row_a[k] and row_b[k] != row_b[k]), f"{label}: {k}"
        assert set(arr_a) <= set(arr_b), label
        for k in arr_a:
            assert np.array_equal(arr_a[k], arr_b[k], equal_nan=True), f"{label}: array {k}"
        assert np.array_equal(arr_b["e"], dc_cfg["controller"]["w_ref"] - arr_b["x"][:, 1], equal_nan=True)
        errors[(a.algorithm["name"], a.seed)] = (row_a["mean_abs_error"], row_a["n_evaluations"])
    # the runs did search, and their seeds differ (what is compared is not one trivial run)
    assert errors[("mde", 0)][1] > 0 and errors[("mde", 0)][0] != errors[("mde", 1)][0]


def test_the_instance_passes_the_plant_checks():
    from motorde.problems import online_window as ow

    assert ow.check_plant(ow.PLANTS["dc_motor"]) == []
    assert ow.PLANTS["dc_motor"].output == 1 and set(ow.CONTROLLERS["dc_inverse_dynamics"].gains) == {
        "kp", "kd", "p1p6_sign"}
