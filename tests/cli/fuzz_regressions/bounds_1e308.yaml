# validated; run leaked RuntimeWarnings (p_max - p_min = inf)
experiment: reg
seeds: 2
plant:
  t_final: 0.15
optimiser:
  G_max: 10
  engine: numpy
algorithms:
- name: mde
  variants:
  - name: current-to-rand/1
    F: 0.5
    K: 0.4
- name: oracle
bounds:
  p_min:
  - -1.0e+308
  - -1.0e+308
  - -1.0e+308
  - -1.0e+308
  - -1.0e+308
  - -1.0e+308
  p_max:
  - 1.0e+308
  - 1.0e+308
  - 1.0e+308
  - 1.0e+308
  - 1.0e+308
  - 1.0e+308
