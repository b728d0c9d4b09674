"""``python -m motorde.kernels.warm`` compiles every kernel signature that real runs use.

A signature the warm-up misses would be compiled on the user's first run (the cold start this
module exists to avoid), so the test runs the warm-up, then small real runs of every compiled
path (DC-motor MDE, Exp 4 NSGA-II and PSO compiled whole and in the Python loop around the numba
window problem, the CVT simulation in small and large batches, its sensitivities and the
solve_ivp reference right-hand side), and requires that no dispatcher gained a signature. In a
fresh interpreter, so that the dispatchers start empty.
"""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]

PROBE = r"""
import json
import numpy as np
import yaml
from motorde.kernels import dc_kernels, moo_kernels, warm
from motorde.kernels import cvt as cvt_kernels

def signatures():
    out = {}
    for mod in (dc_kernels, moo_kernels, cvt_kernels):
        for name, obj in vars(mod).items():
            if hasattr(obj, "signatures") and hasattr(obj, "py_func"):
                out[f"{mod.__name__}.{name}"] = {str(s) for s in obj.signatures}
    return out

warm.main([])
before = signatures()

from motorde.families.dc_motor import loop as dm
from motorde.runner.config import resolve_config
from motorde.core.schema import resolve
cfg = resolve(dm.SCHEMA, {"plant": {"t_final": 0.1}})
cfg["optimiser"]["engine"] = "numba"
dm.closed_loop(cfg, "mde", {"name": "current-to-rand/1", "F": 0.5, "K": 0.4}, 0, 1)
with open("configs/exp4.yaml") as fh:
    raw = yaml.safe_load(fh)
raw["plant"] = {**raw["plant"], "t_final": 0.15}
raw["optimiser"] = {**raw.get("optimiser", {}), "G_max": 2}
for over in ("next", "window"):
    raw["window"] = {**raw.get("window", {}), "constraint_u_over": over}
    c4 = resolve_config(raw)
    c4["optimiser"]["engine"] = "numba"
    for entry in c4["algorithms"]:
        variant = {**entry["variants"][0], "params": entry.get("params", {})}
        dm.closed_loop(c4, entry["name"], variant, 0, c4["base_seed"])
        dm.closed_loop(c4, entry["name"], variant, 0, c4["base_seed"], whole_run=False)  # the baseline

from motorde.plants import cvt
P = cvt.CVTParams(dt=0.05, t_final=0.5, rho=1000.0, r_c=0.2005, r_s=0.05, J_eq=1e-8, mu=0.3)
x = np.array([28.8, 0.00176, 0.0203, 0.055, 5.02, 0.0172])
cvt.simulate(np.tile(x, (9, 1)), P)
cvt.simulate(x[None, :], P)
cvt.sensitivities(x[None, :], P)
cvt.closed_loop_rhs(x, P)(0.1, np.array([7.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]))

after = signatures()
print(json.dumps({k: sorted(v - before.get(k, set())) for k, v in after.items() if v - before.get(k, set())}))
"""


def test_no_kernel_compiles_after_the_warm_up():
    p = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stderr[-3000:]
    new = json.loads(p.stdout.strip().splitlines()[-1])
    assert new == {}, f"signatures compiled after the warm-up (add them to motorde/kernels/warm.py): {new}"
