experiment: exp1
family: dc_motor
description: "Experiment 1 (Table 2): MDE-IIP-NDSM, external memory and L_p compromise."
seeds: 30
base_seed: 20171029

# Every key below is at its documented default (see `motorde options dc_motor` and
# docs/reproduction.md); they are spelled out so the experiment is readable on its own.
plant:
  dt: 0.005            # Delta t, Sec. IV
  t_final: 3.0         # t_f, Sec. IV
  x0: [0.0, 0.0, 0.0]  # eq. (20)
  u_initial: 20.0      # Algorithm 1 line 5
  drift: 0.1           # Table 1
  load: 0.05           # Table 1
  load_window: [1.0, 2.0]
  clip_u: false        # reading note 3
controller:
  kp: 34524.0
  kd: 368.0
  w_ref: 52.35
  p1p6_sign: derived   # reading note 2
  acceleration: model  # reading note 2
  timing: current      # reading note 0
  u_min: 0.0           # reading note 3: from the oracle's range, docs/reproduction.md
  u_max: 36.0
window:
  dw: 0.05             # Delta w, Sec. IV
  quadrature: rectangle
  constraint_u: applied
bounds:
  p_min: [0.0, 0.0, 0.0, 0.0, 0.0, -150.0]
  p_max: [2.0, 1200.0, 5.0, 100.0, 10.0, 150.0]
optimiser:
  NP: 25
  G_max: 50
  CR: 0.8
  ranking: lp
  tie_rule: coin
  survival: pareto
  bounds_handling: constraint
  violation_measure: magnitude  # reading note 4: Deb's rule [23]; "count" destabilises, docs/reproduction.md
  current_to_rand_bin_base: r3
decision:
  rule: lp
  set: archive
  weights: [0.8, 0.2]
  eta: 2.0
filter:
  kind: ema
  alpha: 0.5
  init: first
memory:
  enabled: true
  reevaluate: true
  seed_fraction: 0.5
  seed_previous: filtered
algorithms:
  - name: mde
    variants:  # F and K of Table 2
      - {name: rand/1/bin, F: 0.5}
      - {name: best/1/bin, F: 0.6}
      - {name: rand/1/exp, F: 0.4}
      - {name: best/1/exp, F: 0.6}
      - {name: current-to-best/1/bin, F: 0.5, K: 0.5}
      - {name: current-to-rand/1/bin, F: 0.5, K: 0.4}
      - {name: current-to-best/1, F: 0.5, K: 0.5}
      - {name: current-to-rand/1, F: 0.5, K: 0.4}
      - {name: rand/2/dir, F: 0.5}
  - name: oracle   # controller given the true p(t): a reference, not a bound
  - name: nominal  # the controller with Table 1's nominal parameters, never tuned: the bar to beat
