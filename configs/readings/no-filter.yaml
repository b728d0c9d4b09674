# The eq. (28) filter left out: the printed formula does not contain the optimiser's output,
# so one reading is that the chosen vector is applied unfiltered (reading note 8).
# Measured (docs/ablations/exp1_dc_options.md): current-to-rand/1 0.425 -> 0.260 rad/s in Exp 1.
reading:
  name: no-filter
  family: dc_motor
  about: "No eq. (28) filter: the chosen p is applied as it is (reading note 8)."
filter:
  kind: none
