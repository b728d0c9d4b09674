# Published values of Villarreal-Cervantes et al., IEEE Access 5 (2017), Tables 2-8, as printed in
# the extracted text (../shared/seeds/000_3c0df3d233aed5d7.txt). Values are stored as printed,
# never corrected. Rows that are garbled in the source carry `flags` and a `note` (reading note 15).
# p-values are kept as the printed text so their printed precision survives.
#
# Variant keys are motorde's names (configs/exp1.yaml); `label` is the paper's row label.
source: "Villarreal-Cervantes, Rodriguez-Molina, Garcia-Cuevas, Mezura-Montes. Multi-Objective On-Line
  Optimization Approach for the DC Motor Controller Tuning Using Differential Evolution. IEEE Access 5, 2017."
n_runs: 30
flag_meanings:
  name_missing: "the source prints 9 value rows under 8 names; this row's name is inferred from the row order"
  best_above_worst: "Best is larger than Worst (and than the mean): the row is internally inconsistent"
  std_garbled: "the printed std is not a plausible number (extraction or typesetting damage)"
  label_typo: "the row label is misspelt in the source; the variant is unambiguous"
  rank_sum_mismatch: "R+ + R- differs from n(n+1)/2 = 465 for n = 30"

performance:
  table2:
    experiment: exp1
    algorithm: mde
    caption: "Experiment 1: Performance of MDE-IIP-NDSM variants. The best variant is Current to Rand/1 (mean 0.1339)."
    rows:
      - {variant: rand/1/bin,            label: "Rand/1/Bin",             F: 0.5, K: null, mean: 0.1913, std: 0.2839, best: 0.1653, worst: 0.2201, mean_nds: 3.681}
      - {variant: best/1/bin,            label: "Best/1/Bin",             F: 0.6, K: null, mean: 0.1645, std: 0.3237, best: 0.1356, worst: 0.1997, mean_nds: 4.307}
      - {variant: rand/1/exp,            label: "Rand/1/Exp",             F: 0.4, K: null, mean: 0.1860, std: 0.2990, best: 0.1554, worst: 0.2384, mean_nds: 3.725}
      - {variant: best/1/exp,            label: "Best/1/Exp",             F: 0.6, K: null, mean: 0.1806, std: 0.3208, best: 0.1559, worst: 0.2172, mean_nds: 2.551}
      - {variant: current-to-best/1/bin, label: "Current to Best/1/Bin",  F: 0.5, K: 0.5,  mean: 0.1501, std: 0.3045, best: 0.1263, worst: 0.2003, mean_nds: 3.547}
      - {variant: current-to-rand/1/bin, label: "Current to Rand/1/Bin",  F: 0.5, K: 0.4,  mean: 0.1623, std: 0.2477, best: 0.1440, worst: 0.1957, mean_nds: 3.575}
      - {variant: current-to-best/1,     label: "Current to Best/1",      F: 0.5, K: 0.5,  mean: 0.1710, std: 0.3435, best: 0.1491, worst: 0.2176, mean_nds: 11.14}
      - {variant: current-to-rand/1,     label: "Current to Rand/1",      F: 0.5, K: 0.4,  mean: 0.1339, std: 0.2237, best: 0.1168, worst: 0.1518, mean_nds: 4.740}
      - {variant: rand/2/dir,            label: "Rand/2/Dir",             F: 0.5, K: null, mean: 0.6682, std: 2.7990, best: 0.2922, worst: 3.8750, mean_nds: 8.184}
  table3:
    experiment: exp2
    algorithm: mde
    caption: "Experiment 2: without the external memory, with the preference handling. Best: Current to Best/1/Bin (0.2630)."
    rows:
      - {variant: rand/1/bin,            label: "Rand/1/Bin",             mean: 0.6815, std: 0.9745, best: 0.5602, worst: 0.8034}
      - {variant: best/1/bin,            label: "Best/1/Bin",             mean: 0.2923, std: 0.6928, best: 0.2231, worst: 0.4129}
      - {variant: rand/1/exp,            label: "Rand/1/Exp",             mean: 0.7963, std: 1.1730, best: 0.6397, worst: 0.9213}
      - {variant: best/1/exp,            label: "Best/1/Exp",             mean: 0.5535, std: 0.9235, best: 0.4461, worst: 0.7194}
      - {variant: current-to-best/1/bin, label: "Current to Best/1/Bin",  mean: 0.2630, std: 0.5375, best: 0.2198, worst: 0.3343}
      - {variant: current-to-rand/1/bin, label: "Current to Band/1/Bin",  mean: 0.5098, std: 0.6967, best: 0.4163, worst: 0.6169,
         flags: [label_typo], note: "printed 'Current to Band/1/Bin'"}
      - {variant: current-to-best/1,     label: "Current to Best/1",      mean: 0.3057, std: 0.5920, best: 0.2368, worst: 0.3829}
      - {variant: current-to-rand/1,     label: "Current to Rand/1",      mean: 0.5079, std: 0.7893, best: 0.3868, worst: 0.6283}
      - {variant: rand/2/dir,            label: "Rand/2/Dir",             mean: 2.4640, std: 3.4690, best: 2.1800, worst: 3.0710}
  table4:
    experiment: exp3
    algorithm: mde
    caption: "Experiment 3: without the external memory and the preference handling (lowest J1). Best: Current to Best/1/Bin (0.2544)."
    rows:
      - {variant: rand/1/bin,            label: "Rand/1/Bin",             mean: 0.6587, std: 0.8867, best: 0.5665, worst: 0.8390}
      - {variant: best/1/bin,            label: "Best/1/Bin",             mean: 0.3120, std: 0.7622, best: 0.2325, worst: 0.4846}
      - {variant: rand/1/exp,            label: "Rand/1/Exp",             mean: 0.7879, std: 1.1620, best: 0.5969, worst: 0.9510}
      - {variant: best/1/exp,            label: "Best/1/Exp",             mean: 0.5509, std: 0.9632, best: 0.4119, worst: 0.7148}
      - {variant: current-to-best/1/bin, label: "Current to Best/1/Bin",  mean: 0.2544, std: 0.4575, best: 0.1994, worst: 0.3477,
         note: "bold in the source; the caption's best value 0.2544 fixes the row order"}
      - {variant: current-to-rand/1/bin, label: "Current to Rand/1/Bin",  mean: 0.2667, std: 0.5173, best: 0.7699, worst: 0.4100,
         flags: [best_above_worst], note: "Best 0.7699 > Worst 0.4100 > mean 0.2667"}
      - {variant: current-to-best/1,     label: null,                     mean: 0.3032, std: 0.5704, best: 0.2468, worst: 0.4212,
         flags: [name_missing], note: "'Current to Best/1' is missing from the printed names; the 7th of 9 value rows (Table 2 order)"}
      - {variant: current-to-rand/1,     label: "Current to Rand/1",      mean: 0.5091, std: 0.7779, best: 0.4257, worst: 0.6263}
      - {variant: rand/2/dir,            label: "Rand/2/Dir",             mean: 3.7050, std: 120500, best: 2.0020, worst: 40.960,
         flags: [std_garbled], note: "std printed as '120500'"}
  table5:
    experiment: exp4
    caption: "Experiment 4: Performance of NSGAII and PSO."
    rows:
      - {algorithm: nsga2, variant: nsga2, label: "NSGAII", mean: 0.7096, std: 1.122,  best: 0.5661, worst: 0.966}
      - {algorithm: pso,   variant: pso,   label: "PSO",    mean: 0.2138, std: 0.4569, best: 0.1172, worst: 0.3315}

# Wilcoxon signed-rank tables. Each row compares the Exp 1 variant `variant` (first) with
# `against` (second); R+ counts the ranks where Exp 1 is better. p is the printed text.
wilcoxon:
  table6:
    caption: "Wilcoxon signed ranks test: Experiment 1 versus Experiment 2."
    first: exp1
    rows:
      - {variant: rand/1/bin,            against: {experiment: exp2, algorithm: mde, variant: rand/1/bin},            r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: best/1/bin,            against: {experiment: exp2, algorithm: mde, variant: best/1/bin},            r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: rand/1/exp,            against: {experiment: exp2, algorithm: mde, variant: rand/1/exp},            r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: best/1/exp,            against: {experiment: exp2, algorithm: mde, variant: best/1/exp},            r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: current-to-rand/1/bin, against: {experiment: exp2, algorithm: mde, variant: current-to-rand/1/bin}, r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: current-to-best/1/bin, against: {experiment: exp2, algorithm: mde, variant: current-to-best/1/bin}, r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: current-to-rand/1,     against: {experiment: exp2, algorithm: mde, variant: current-to-rand/1},     r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: current-to-best/1,     against: {experiment: exp2, algorithm: mde, variant: current-to-best/1},     r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: rand/2/dir,            against: {experiment: exp2, algorithm: mde, variant: rand/2/dir},            r_plus: 463, r_minus: 2, p: "5.5E-9"}
  table7:
    caption: "Wilcoxon signed ranks test: Experiment 1 versus Experiment 3."
    first: exp1
    rows:
      - {variant: rand/1/bin,            against: {experiment: exp3, algorithm: mde, variant: rand/1/bin},            r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: best/1/bin,            against: {experiment: exp3, algorithm: mde, variant: best/1/bin},            r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: rand/1/exp,            against: {experiment: exp3, algorithm: mde, variant: rand/1/exp},            r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: best/1/exp,            against: {experiment: exp3, algorithm: mde, variant: best/1/exp},            r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: current-to-rand/1/bin, against: {experiment: exp3, algorithm: mde, variant: current-to-rand/1/bin}, r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: current-to-best/1/bin, against: {experiment: exp3, algorithm: mde, variant: current-to-best/1/bin}, r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: current-to-rand/1,     against: {experiment: exp3, algorithm: mde, variant: current-to-rand/1},     r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: current-to-best/1,     against: {experiment: exp3, algorithm: mde, variant: current-to-best/1},     r_plus: 465, r_minus: 0, p: "1.8E-9"}
      - {variant: rand/2/dir,            against: {experiment: exp3, algorithm: mde, variant: rand/2/dir},            r_plus: 458, r_minus: 2, p: "3.5E-8",
         flags: [rank_sum_mismatch], note: "R+ + R- = 460, not 465"}
  table8:
    caption: "Wilcoxon signed ranks test: Experiment 1 versus Experiment 4 (PSO, NSGAII)."
    first: exp1
    rows:
      - {variant: rand/1/bin,            against: {experiment: exp4, algorithm: pso,   variant: pso},   r_plus: 304, r_minus: 161, p: "0.1459"}
      - {variant: rand/1/bin,            against: {experiment: exp4, algorithm: nsga2, variant: nsga2}, r_plus: 465, r_minus: 0,   p: "1.8E-9"}
      - {variant: best/1/bin,            against: {experiment: exp4, algorithm: pso,   variant: pso},   r_plus: 387, r_minus: 78,  p: "0.0009"}
      - {variant: best/1/bin,            against: {experiment: exp4, algorithm: nsga2, variant: nsga2}, r_plus: 465, r_minus: 0,   p: "1.8E-9"}
      - {variant: rand/1/exp,            against: {experiment: exp4, algorithm: pso,   variant: pso},   r_plus: 318, r_minus: 147, p: "0.0803"}
      - {variant: rand/1/exp,            against: {experiment: exp4, algorithm: nsga2, variant: nsga2}, r_plus: 465, r_minus: 0,   p: "1.8E-9"}
      - {variant: best/1/exp,            against: {experiment: exp4, algorithm: pso,   variant: pso},   r_plus: 338, r_minus: 127, p: "0.0293"}
      - {variant: best/1/exp,            against: {experiment: exp4, algorithm: nsga2, variant: nsga2}, r_plus: 465, r_minus: 0,   p: "1.8E-9"}
      - {variant: current-to-rand/1/bin, against: {experiment: exp4, algorithm: pso,   variant: pso},   r_plus: 401, r_minus: 64,  p: "0.0002"}
      - {variant: current-to-rand/1/bin, against: {experiment: exp4, algorithm: nsga2, variant: nsga2}, r_plus: 465, r_minus: 0,   p: "1.8E-9"}
      - {variant: current-to-best/1/bin, against: {experiment: exp4, algorithm: pso,   variant: pso},   r_plus: 440, r_minus: 25,  p: "1.69E-6"}
      - {variant: current-to-best/1/bin, against: {experiment: exp4, algorithm: nsga2, variant: nsga2}, r_plus: 465, r_minus: 0,   p: "1.8E-9"}
      - {variant: current-to-rand/1,     against: {experiment: exp4, algorithm: pso,   variant: pso},   r_plus: 455, r_minus: 10,  p: "8E-8"}
      - {variant: current-to-rand/1,     against: {experiment: exp4, algorithm: nsga2, variant: nsga2}, r_plus: 465, r_minus: 0,   p: "1.8E-9"}
      - {variant: current-to-best/1,     against: {experiment: exp4, algorithm: pso,   variant: pso},   r_plus: 368, r_minus: 97,  p: "0.0043"}
      - {variant: current-to-best/1,     against: {experiment: exp4, algorithm: nsga2, variant: nsga2}, r_plus: 465, r_minus: 0,   p: "1.8E-9"}
      - {variant: rand/2/dir,            against: {experiment: exp4, algorithm: pso,   variant: pso},   r_plus: 0,   r_minus: 465, p: "1.8E-9"}
      - {variant: rand/2/dir,            against: {experiment: exp4, algorithm: nsga2, variant: nsga2}, r_plus: 362, r_minus: 103, p: "0.0066"}
