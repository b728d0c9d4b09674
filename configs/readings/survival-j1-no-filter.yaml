# The two options that move the random-base variants most, together: J1 survival (Table 4
# caption) and no eq. (28) filter (reading note 8). Not in the ablation table; an overlay for
# the reading-robustness study.
reading:
  name: survival-j1-no-filter
  family: dc_motor
  about: "J1 decides survival and no eq. (28) filter."
optimiser:
  survival: j1
filter:
  kind: none
