# The project's default reading of the DC-motor paper, every reading key spelt out at its
# documented default (docs/reproduction.md, section 3). Applying it to exp1-exp4 changes no run
# key: it is the reference the other overlays differ from. Keys that define an experiment
# (memory.enabled, decision.set, decision.rule) are left to the experiment's own config.
reading:
  name: default
  family: dc_motor
  about: "The register's defaults (docs/reproduction.md): nothing changes."
controller:
  p1p6_sign: derived          # note 2: the sign derived from eq. (1)
  acceleration: model         # note 2
  timing: current             # note 0
window:
  quadrature: rectangle       # note 9
  constraint_u: applied       # note 3
  constraint_u_over: next     # note 3
optimiser:
  ranking: lp                 # note 10
  tie_rule: coin              # Algorithm 2
  survival: pareto            # Sec. III.B.2
  bounds_handling: constraint # note 5
  violation_measure: magnitude  # note 4 (Deb's rule)
  current_to_rand_bin_base: r3  # note 10
filter:
  kind: ema                   # note 8
  alpha: 0.5
  init: first
