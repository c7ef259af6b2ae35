base: ../configs/rephasing-750km.yaml
description: a zip of two parameters and a logspace
axes:
  - name: delta_a_m
    values: [-100, 0, 100]
  - zip:
      - name: deputy.thrust_N
        logspace: {start: 0.01, stop: 0.2, num: 3}
      - name: solver.max_iterations
        values: [80, 60, 40]
  - name: maneuver.roe_initial_m[1]
    linspace: {start: -10, stop: 10, num: 2}
  - name: delta_dlambda_m
    values: [1000]
output: ../results/fuzz.h5
