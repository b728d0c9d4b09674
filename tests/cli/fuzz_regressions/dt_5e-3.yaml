# YAML 1.1 read 5e-3 as a string: refused although it is a number
# expect: ok
experiment: reg
seeds: 2
plant:
  t_final: 0.15
  dt: 5e-3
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
