# Thesis 5.2.1 (case B, planar rendezvous): cost against thrust level. The minimum thrust
# of this transfer is 0.01746 N (roeopt solve --json: min_thrust_N), so the log grid runs
# from below it (infeasible rows) to 20 times it (0.349 N), with the thesis's levels
# (0.035, 0.070, 0.0875 N) falling in between. logspace start/stop are thrust values.
base: ../configs/case-b-planar-25.4.yaml
axes:
  - name: deputy.thrust_N
    logspace: {start: 0.015, stop: 0.35, num: 61}
output: ../results/thrust-trade-2d.h5
