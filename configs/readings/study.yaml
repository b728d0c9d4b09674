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
# Factors form blocks: by default one per family (the DC-motor factors of Exp 1-4, the CVT ones),
# or the block a factor names (`block:`): Exp 4's NSGA-II / PSO readings and rand/2/dir's order.
# Each block has its own screening and follow-up, every other block at its defaults (whose runs
# are then shared with the default reading).
screening:
  design: plackett_burman      # pyDOE3.pbdesign: 24 points for the 20 DC factors, 12 for the 9 Exp 4 ones,
                               # 8 for the 6 CVT ones; rand/2/dir's one factor of 4 levels: each level
# The protocol (docs/readings.md, "The protocol"), fixed before the study runs; its hash is the
# `protocol` column of design.csv and results/readings/protocol.json holds it. The fit sees the
# fit responses only: they rank the follow-up factors of the fitted blocks (the blocks whose
# factors change Exp 1 or Exp 2, the experiments of Tables 2-3) and choose the fitted reading among
# the baseline and those blocks' points. Everything else is hold-out and enters no choice.
protocol:
  fit: [fit_loss]              # Tables 2-3: mean, std, best, worst, mean_nds of each row
  holdout:                     # computed from what the fit never sees
    - fid_spearman_table4      # Table 4's order over its 6 undamaged rows (the fidelity score's)
    - hold_spearman_t4_all     # ... over all 9 rows (the damaged rows' means are intact)
    - hold_log_t45             # Tables 4-5 magnitudes: median |log(ours/paper)| of mean |e|, 11 rows
    - hold_t5_order            # Table 5: PSO below NSGA-II (+1) or not (-1)
    - hold_t5_loss             # Table 5's cells, as the fit loss measures a cell
    - hold_t6_agree            # Tables 6-8: rows whose verdict (direction, p < the paper's alpha) is the paper's
    - hold_t7_agree
    - hold_t8_agree
    - hold_t8_pso_agree        # Table 8's PSO rows: the paper's pattern (PSO level with rand/1/bin, beats rand/2/dir)
    - hold_t68_agree           # of the 36 rows
    - hold_t68_direction
    - fid_claims_reproduced
    - stat_C1
    - stat_C2
    - stat_C3
    - stat_C4
    - stat_C5
    - stat_C6
    - verdict_C1
    - verdict_C2
    - verdict_C3
    - verdict_C4
    - verdict_C5
    - verdict_C6
    - verdict_T5
    - verdict_T6
    - verdict_T7
    - verdict_T8
  # Table 6 (Exp 1 against Exp 2) is nearly implied by Tables 2-3, which give both sides' means:
  # reported as hold-out, marked as such
  nearly_implied: [hold_t6_agree, stat_C1, verdict_C1, verdict_T6]
  exploratory:                 # blocks that change no fit response: what ranks their follow-up
    exp4: [hold_t5_order, hold_t5_loss, hold_t8_pso_agree, stat_C3, stat_C4, stat_C6]
    cvt: [stat_D1]
  ties:
    rank: study_order          # equal importance: the factor listed first below first
    level: default             # equal mean fit loss at both levels: the default level
    fit: first_point           # equal fit loss: the first point (baseline, screening, follow-up order)
followup:
  factors: 4                   # per block, a full factorial (2^4 = 16 points) on the largest standardised effects
  others: best                 # the fitted blocks' remaining factors at their lower-fit-loss level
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
    labels: [0_to_36, minus36_to_36]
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
  # --- rand/2/dir's "f(w1) < f(w2)" (reading note 18; docs/reproduction.md lists every reading): one
  # factor of four levels, a block of its own (J1 and L_p are the `ranking` factor's two levels)
  - name: dir_order
    key: optimiser.dir_order
    levels: [ranking, pareto_crowding, feasibility_rules, draw]
    experiments: [exp1, exp2, exp3]      # MDE only
    block: rand2dir
  # --- Exp 4: what [31] and [32] leave open (reading note 16; docs/reproduction-exp4.md). The block
  # changes only Exp 4, so no fit response: it is exploratory (protocol.exploratory.exp4)
  - name: exp4_memory
    key: memory.enabled
    levels: [false, true]                # the external memory (with the config's decision set)
    experiments: [exp4]
    block: exp4
  - name: exp4_induced
    key: memory.seed_fraction
    levels: [0.5, 0.0]                   # with the memory: half of NP induced from it, or none
    experiments: [exp4]
    block: exp4
  - name: exp4_decision_set
    key: decision.set
    levels: [population, archive]        # with the memory: L_p over the last population or the memory
    experiments: [exp4]
    block: exp4
  - name: nsga2_constraints
    key: algorithms[0].params.constraint_handling
    levels: [constrained_domination, feasibility_rules]   # Deb et al. 2002 Sec. V, or the paper's Sec. III.B.2
    experiments: [exp4]
    block: exp4
  - name: pso_constraints
    key: algorithms[1].params.constraint_handling
    levels: [feasibility_rules, constrained_domination]   # the personal-best update
    experiments: [exp4]
    block: exp4
  - name: pso_form
    labels: [constriction, inertia]
    levels:                              # Clerc's constriction, or Shi and Eberhart's inertia 0.9 -> 0.4 with c = 2
      - {"algorithms[1].params.form": constriction, "algorithms[1].params.phi1": 2.05, "algorithms[1].params.phi2": 2.05}
      - {"algorithms[1].params.form": inertia, "algorithms[1].params.phi1": 2.0, "algorithms[1].params.phi2": 2.0}
    experiments: [exp4]
    block: exp4
  - name: pso_topology
    key: algorithms[1].params.topology
    levels: [global, ring]               # gbest or lbest (i-1, i, i+1)
    experiments: [exp4]
    block: exp4
  - name: pso_leader
    key: algorithms[1].params.leader
    levels: [archive, best]              # from the non-dominated positions, or the best by optimiser.ranking
    experiments: [exp4]
    block: exp4
  - name: pso_vmax
    key: algorithms[1].params.v_max
    levels: [1.0, null]                  # velocity clamped to the box width, or not clamped
    labels: [box_width, unclamped]
    experiments: [exp4]
    block: exp4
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
    labels: [ours, matlab]
    levels:                              # Matlab's default limits (MaxIter 400, TolFun 1e-6, MaxFunEvals 600)
      - {goal_attainment.maxiter: 100, goal_attainment.ftol: 1.0e-8, goal_attainment.max_evaluations: null}
      - {goal_attainment.maxiter: 400, goal_attainment.ftol: 1.0e-6, goal_attainment.max_evaluations: 600}
    experiments: [cvt]
