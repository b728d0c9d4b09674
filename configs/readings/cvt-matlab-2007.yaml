# The CVT paper's goal attainment as a 2007 Matlab SQP run would have executed it, with the
# gradients the paper states (sensitivity equations 28-29): an iterate whose simulation fails
# ends the run ("could not provide any result"), Matlab's default limits (MaxIter 400, TolFun
# 1e-6, MaxFunEvals 100 x 6 variables), the raw design vector (no scaling) and no box bounds
# (the paper states none; only g1..g9 bound the iterates). Measured against Table II in
# docs/reproduction-cvt.md, "SQP readings".
reading:
  name: cvt-matlab-2007
  family: cvt
  about: "2007 Matlab SQP: ODE failure = no result, Matlab limits, unscaled, no box; sensitivity gradients."
goal_attainment:
  ode_failure: diverge
  maxiter: 400
  ftol: 1.0e-6
  max_evaluations: 600
  scaling: none
  box_bounds: false
