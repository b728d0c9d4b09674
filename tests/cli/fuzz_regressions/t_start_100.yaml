# validated, then run: ValueError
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
metrics:
  t_start: 100
