# An inverted pendulum tuned on-line (examples/pendulum_plugin): MDE-IIP-NDSM with two DE variants,
# NSGA-II, and the oracle and nominal baselines. After `pip install -e examples/pendulum_plugin`:
#   motorde run examples/pendulum_plugin/pendulum.yaml --jobs 2
#   motorde stats results          # the generic report: summary, compare, data quality, per-run arrays
experiment: pendulum
family: online
description: "Inverted pendulum with drifting friction, a load step and a torque pulse, tuned on-line."
seeds: 2
plant:
  name: pendulum
  dt: 0.01
  t_final: 4.0
  u_initial: 0.0
  clip_u: true
controller:
  name: pendulum_fl
  gains: {kp: 100.0, kd: 20.0}
  u_min: -2.0
  u_max: 2.0
reference: {kind: step, value: 0.3, t_step: 1.0}
window: {dw: 0.1}
bounds:
  p_min: [5.0, 0.0, 2.0]
  p_max: [40.0, 2.0, 16.0]
optimiser:
  engine: numpy      # numba: the compiled window loop around the plugin's functions (bench/bench_online.py)
  NP: 12
  G_max: 8
  violation_measure: magnitude
metrics:
  t_start: 0.2
algorithms:
  - name: mde
    variants:
      - {name: rand/1/bin, F: 0.5}
      - {name: current-to-rand/1, F: 0.5, K: 0.4}
  - nsga2
  - oracle
  - nominal
