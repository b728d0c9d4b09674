# validate: hang in _short's repr of the expanded value
experiment: reg
seeds:
  - &a0 [x, x, x, x, x, x, x, x, x]
  - &a1 [*a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0, *a0]
  - &a2 [*a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1, *a1]
  - &a3 [*a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2, *a2]
  - &a4 [*a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3, *a3]
  - &a5 [*a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4, *a4]
  - &a6 [*a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5, *a5]
  - &a7 [*a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6, *a6]
  - &a8 [*a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7, *a7]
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
