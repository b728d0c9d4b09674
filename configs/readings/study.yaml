# The reading-robustness study of issue 12: `motorde readings configs/readings/study.yaml`
# (or `make readings`). Every design point runs each experiment below under one reading, i.e.
# one level of every factor. docs/readings.md explains the design, the outputs and the fit.
study: readings
description: "Which readings of the DC-motor paper reproduce which of its results."
out: results/readings
# Seeds per design point. At 5 seeds the screening estimates effects on the claims' statistics,
# but no signed-rank test of 5 pairs can reach C1-C2's p < 0.001 (it needs >= 11 pairs) or C3's
# p < 0.01 (>= 8): the claims module calls those untestable. The follow-up points, where one-factor
# pairs decide the claims, run enough seeds for every test.
seeds: {exp1: 5, exp2: 5, exp3: 5, exp4: 5, cvt: 1}   # goal attainment is deterministic
experiments:                   # paths relative to this file
  exp1: ../exp1.yaml
  exp2: ../exp2.yaml
  exp3: ../exp3.yaml
  exp4: ../exp4.yaml
  cvt: ../cvt_goal_attainment.yaml    # claim D1 (CVT start sensitivity): the SQP reading factors
set: {}                        # dotted keys put into every experiment whose family has them (tests use this)
# Factors form one block per family: the DC-motor factors (Exp 1-4) and the CVT ones change
# different experiments, so each block has its own screening and follow-up, the other block at
# its defaults (whose runs are then shared with the default reading).
screening:
  design: plackett_burman      # pyDOE3.pbdesign: 20 points for the 18 DC factors, 8 for the 6 CVT ones
followup:
  factors: 4                   # per block, a full factorial (2^4 = 16 points) on the largest standardised effects
  others: best                 # the remaining factors at their lower-fit-loss level
  seeds: {exp1: 11, exp2: 11, exp3: 11, exp4: 8, cvt: 1}
fit:
  reading: paper_fit.yaml      # written here (beside this file) by the study
  out: results/paper_fit
  report: results/paper_fit/report
  seeds: 30

# Each factor: two levels, the literal default first. `experiments` lists the experiments the
# factor can change (default: those whose family has its keys, when that is one family); the
# others keep their config and share their runs across points (the
# omissions are checked by tests/study/test_readings_factor_scope.py). Left out: the
# unstable levels (controller.timing: delayed, controller.acceleration: difference,
# memory.reevaluate: false all diverge, docs/ablations/exp1_dc_options.md) and decision.rule,
# which defines Exp 3.
factors:
  - name: survival
    key: optimiser.survival
    levels: [pareto, j1]                 # reading note 12: the Table 4 caption's J1 survival
    experiments: [exp1, exp2, exp3]      # MDE only
  - name: tie_rule
    key: optimiser.tie_rule
    levels: [coin, parent]               # DCM text vs the CVT paper's Fig. 3
    experiments: [exp1, exp2, exp3]
  - name: violation_measure
    key: optimiser.violation_measure
    levels: [magnitude, count]           # reading note 4
    experiments: [exp1, exp2, exp3, exp4]  # (the CVT family has this key too)
  - name: filter_kind
    key: filter.kind
    levels: [ema, two_tap]               # reading note 8: the low-pass reading vs eq. (28) as printed
  - name: filter_init
    key: filter.init
    levels: [first, zero]                # Algorithm 1 line 1: p_bar = 0
  - name: constraint_u
    key: window.constraint_u
    levels: [applied, raw]               # reading note 3: u after or before the filter in g1/g2
  - name: constraint_u_over
    key: window.constraint_u_over
    levels: [next, window]               # eqs. (15)-(16) "t_n in Omega"
  - name: decision_set
    key: decision.set
    levels: [archive, population]        # reading notes 7/12 (only with the memory: Exp 1)
    experiments: [exp1]
  - name: seed_previous
    key: memory.seed_previous
    levels: [filtered, none]             # reading note 8 / issue 11: `none` = nothing carries over between
                                         # windows (Exp 2/3's "memory removed"); docs/reproduction.md sec. 4
  - name: nds_count
    key: memory.nds_count
    levels: [end, start]                 # mean_nds counted after the last generation, or at the window's start
    experiments: [exp1]                  # only with the memory; docs/reproduction.md sec. 5
  - name: memory_cap
    key: memory.cap
    levels: [0, 12]                      # uncapped, or floor(NP/2) members kept by L_p (docs/reproduction.md sec. 5)
    experiments: [exp1]
  - name: seed_fraction
    key: memory.seed_fraction
    levels: [0.5, 1.0]                   # Sec. III "at most fifty percent" vs Algorithm 1 line 10 (EM u random)
    experiments: [exp1]                  # only with the memory
  - name: bounds_handling
    key: optimiser.bounds_handling
    levels: [constraint, clip]           # reading note 5
    experiments: [exp1, exp2, exp3]
  - name: quadrature
    key: window.quadrature
    levels: [rectangle, trapezoid]       # reading note 9
  - name: u_bounds
    levels:                              # reading note 3: the bounds are not given
      - {controller.u_min: 0.0, controller.u_max: 36.0}
      - {controller.u_min: -36.0, controller.u_max: 36.0}
  - name: acceleration
    key: controller.acceleration
    levels: [model, plant]               # reading note 2, the stable levels only
  - name: p1p6_sign
    key: controller.p1p6_sign
    levels: [derived, printed]           # reading note 2
  - name: ranking
    key: optimiser.ranking
    levels: [lp, j1]                     # reading note 10: "best" by L_p or by J1
    experiments: [exp1, exp2, exp3]
  - name: c2r_bin_base
    key: optimiser.current_to_rand_bin_base
    levels: [r3, best]                   # reading note 10: eq. (26) as typeset
    experiments: [exp1, exp2, exp3]
  - name: clip_u
    key: plant.clip_u
    levels: [false, true]                # reading note 3: does the plant saturate u?
  # --- CVT goal attainment (claim D1: 2 of 10 Table II starts converge); docs/reproduction-cvt.md
  - name: cvt_ode_failure
    key: goal_attainment.ode_failure
    levels: [penalise, diverge]          # a failed simulation ends the run: the paper's "no result"
    experiments: [cvt]
  - name: cvt_gradients
    key: goal_attainment.gradients
    levels: [sensitivity, finite_difference]   # eqs. (28)-(29) as stated vs what a 2007 default would do
    experiments: [cvt]
  - name: cvt_scaling
    key: goal_attainment.scaling
    levels: [box, none]                  # an unscaled 2007 call
    experiments: [cvt]
  - name: cvt_box_bounds
    key: goal_attainment.box_bounds
    levels: [true, false]                # the paper states no box
    experiments: [cvt]
  - name: cvt_objective_space
    key: goal_attainment.objective_space
    levels: [normalised, printed]        # eq. (25) as printed: goals on the raw Phi
    experiments: [cvt]
  - name: cvt_matlab_limits
    levels:                              # Matlab's default limits (MaxIter 400, TolFun 1e-6, MaxFunEvals 600)
      - {goal_attainment.maxiter: 100, goal_attainment.ftol: 1.0e-8, goal_attainment.max_evaluations: null}
      - {goal_attainment.maxiter: 400, goal_attainment.ftol: 1.0e-6, goal_attainment.max_evaluations: 600}
    experiments: [cvt]
