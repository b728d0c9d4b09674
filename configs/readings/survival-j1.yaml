# Table 4's caption reading: J1 alone decides survival in the DE (instead of the Pareto
# comparison with the coin of Algorithm 2), with the eq. (28) filter kept as the EMA default.
# Measured (docs/ablations/exp1_dc_options.md, 5 seeds): current-to-rand/1 0.425 -> 0.104 rad/s,
# best/1/bin 0.134 -> 0.117 in Exp 1.
reading:
  name: survival-j1
  family: dc_motor
  about: "J1 decides survival (Table 4 caption); EMA filter of eq. (28) kept."
optimiser:
  survival: j1
filter:
  kind: ema
  alpha: 0.5
  init: first
