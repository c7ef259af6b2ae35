# Thesis 5.2.2 (case C, 3-D rendezvous): cost against thrust level. The minimum thrust of
# this transfer is 0.01785 N (roeopt solve --json: min_thrust_N); the log grid runs from
# below it to 20 times it (0.357 N), covering the thesis's 0.035, 0.070 and 0.140 N.
base: ../configs/case-c-3d-25.4.yaml
axes:
  - name: deputy.thrust_N
    logspace: {start: 0.015, stop: 0.36, num: 61}
output: ../results/thrust-trade-3d.h5
