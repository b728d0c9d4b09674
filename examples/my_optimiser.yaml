# The DC motor of Exp 1 tuned on-line by the single-file plugin examples/my_optimiser.py
# (algorithm gauss_search) beside MDE rand/1/bin, on a shortened horizon so it runs in seconds.
#   motorde run examples/my_optimiser.yaml --plugin examples/my_optimiser.py --jobs 2
base: ../configs/exp1.yaml
experiment: my_optimiser
description: "A plugin optimiser (gauss_search) against MDE rand/1/bin on the DC motor, 0.4 s horizon."
seeds: 2
plugins: [my_optimiser.py]   # beside this file; the same as --plugin examples/my_optimiser.py
plant:
  t_final: 0.4
optimiser:
  engine: numpy   # at this horizon a run takes less than compiling the kernels would in a fresh worker
  NP: 12
  G_max: 10
algorithms:
  - name: mde
    variants:
      - {name: rand/1/bin, F: 0.5}
  - name: gauss_search
    params: {sigma: 0.05, decay: 0.9}
  - oracle
