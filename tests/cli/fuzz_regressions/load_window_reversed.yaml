# accepted silently
experiment: reg
seeds: 2
plant:
  t_final: 0.15
  load_window:
  - 2.0
  - 1.0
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
