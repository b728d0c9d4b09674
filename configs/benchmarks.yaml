experiment: benchmarks
family: benchmarks
description: "Optimiser validation: NSGA-II, PSO and the DE variants (Pareto selection + archive) on ZDT1-3, TNK and SRN."
seeds: 10
base_seed: 20171029

# Every key is at its documented default (`motorde options benchmarks`, docs/reproduction-exp4.md).
benchmark:
  problems: [zdt1, zdt2, zdt3, tnk, srn]
  n_var: 30             # ZDT problems; TNK and SRN have 2 variables
  front_points: 1000    # analytic front sample for IGD and hv_ratio
optimiser:
  NP: 100
  evaluations: 10000    # NP initial + NP per generation: G_max = 99
  violation_measure: magnitude
  CR: 0.8               # DE, as in the DC-motor paper
  ranking: lp
  tie_rule: coin        # Algorithm 2 lines 6-9
  bounds_handling: reflect
  current_to_rand_bin_base: r3
decision:
  weights: [0.8, 0.2]   # only the DE's "lp" ranking uses these
  eta: 2.0
algorithms:
  - name: nsga2
    params: {eta_c: 20.0, p_c: 0.9, p_var: 0.5, eta_m: 20.0, p_m: null}
  - name: pso
    params: {chi: 0.7298, phi1: 2.05, phi2: 2.05, v_max: 1.0, n_leaders: null}
  - name: mde
    variants:  # F and K of Table 2
      - {name: rand/1/bin, F: 0.5}
      - {name: best/1/bin, F: 0.6}
      - {name: rand/1/exp, F: 0.4}
      - {name: best/1/exp, F: 0.6}
      - {name: current-to-best/1/bin, F: 0.5, K: 0.5}
      - {name: current-to-rand/1/bin, F: 0.5, K: 0.4}
      - {name: current-to-best/1, F: 0.5, K: 0.5}
      - {name: current-to-rand/1, F: 0.5, K: 0.4}
      - {name: rand/2/dir, F: 0.5}
