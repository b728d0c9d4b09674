experiment: cvt_goal_attainment
family: cvt
description: "CVT paper Tables I-II: goal attainment (SQP/BFGS, eqs. 24-25), single-objective optima (W), warm starts from MDE solutions, random feasible starts."
seeds: 1
base_seed: 20171029
jobs: 1
plant:
  dt: 0.002            # exponential integrator step; Radau check in tests/plants/test_cvt.py
  t_final: 10.0        # eq. (15)
  x_ref: 3.2           # Sec. 3.1
  x0: [7.5, 0.0, 0.0, 0.0]
# Calibrated unknowns: `motorde calibrate configs/cvt_calibration.yaml` (fit on Table IV rows
# 1, 3, ..., 27; validated on rows 2, 4, ..., 28 and Table I); docs/reproduction-cvt.md.
# rho, r_c, r_s, mu end on their range bounds: the model has a residual Phi2 bias (docs).
model:
  rho: 1000.0          # kg/m^3 (fit; at the lower bound of [1000, 8900])
  r_c: 0.2005          # m (fit; at the g8 feasibility limit of Table IV)
  r_s: 0.05            # m (fit; at the upper bound, little influence)
  J_eq: 1.0e-8         # kg m^2 (not identifiable: Phi changes < 0.1 % over [1e-8, 1e-3])
  mu: 0.3              # eq. (8) (fit; at the upper bound)
  phi2_half: true      # Phi2 = 1/2 int u^2 (eq. 11): the other reading is off by a factor ~2
  r_dynamics: design   # r = m N / 2 in A (eq. 20 as printed); "fixed" r = 0.0254 fits 40x worse
bounds:                # not in the paper; Kp, KI from Table I (p1 sits on the upper corner)
  lower: [12.0, 0.0015, 0.02, 0.02, 5.0, 0.01]
  upper: [40.0, 0.0025, 0.03, 0.10, 10.0, 1.0]
W: [0.4397, 563.3585]  # the paper's W (eq. 15); our recomputed W is reported by `motorde stats`
hypervolume_ref: [1.3, 1400.0]
goal_attainment:
  maxiter: 100
  ftol: 1.0e-8
  tol_feas: 1.0e-6
  goals: [1.0, 1.0]     # Phi^d, eq. (25)
algorithms:
  - name: goal_attainment
    protocols:
      - table_II          # Table II's ten starts and scattering vectors
      - single_objective  # p1, p2 of Table I -> W
      - warm_start        # Sec. 4.3: ten MDE solutions (Table IV), 5 extremes + 5 middle
      - random            # beyond the paper: random feasible starts
    n_random: 20
