# As cvt-matlab-2007, with forward finite-difference gradients (Matlab's default when no
# gradient is supplied; they see the theta_R jumps that the sensitivity equations ignore) in
# place of the sensitivity gradients the paper states. Measured in docs/reproduction-cvt.md.
reading:
  name: cvt-matlab-2007-fd
  family: cvt
  about: "cvt-matlab-2007 with finite-difference gradients."
goal_attainment:
  ode_failure: diverge
  maxiter: 400
  ftol: 1.0e-6
  max_evaluations: 600
  scaling: none
  box_bounds: false
  gradients: finite_difference
