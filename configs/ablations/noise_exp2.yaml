experiment: noise_exp2
family: dc_motor
description: "Measurement-noise ablation (docs/reliability.md): Experiment 2 settings, 0.5 s, 3 seeds."
seeds: 3
base_seed: 20171029
plant: {t_final: 0.5}
optimiser: {engine: numpy}
decision: {set: population}
memory: {enabled: false}
sweep:
  plant.noise_std: [[0.0, 0.0, 0.0], [0.0, 0.01, 0.0], [0.0, 0.05, 0.0]]
algorithms:
  - name: mde
    variants:
      - {name: current-to-rand/1, F: 0.5, K: 0.4}
  - name: oracle
