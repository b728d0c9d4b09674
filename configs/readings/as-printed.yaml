# Every ambiguity read as printed, where the register chose otherwise (docs/reproduction.md,
# section 3): u(t+dt) from x(t) (note 0, line 30), the printed sign of p1*p6 (note 2), the
# number of violated constraints (note 4, Alg. 2 line 14), current-to-rand/1/bin with x_best
# (note 10) and the filter starting from p = 0 (note 8, line 1). Expect divergence: the
# delayed timing alone makes even the oracle diverge.
reading:
  name: as-printed
  family: dc_motor
  about: "The printed text where the register reads otherwise (notes 0, 2, 4, 8, 10): unstable."
controller:
  timing: delayed
  p1p6_sign: printed
optimiser:
  violation_measure: count
  current_to_rand_bin_base: best
filter:
  init: zero
