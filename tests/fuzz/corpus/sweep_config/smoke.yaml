# CI smoke test: 2 x 3 rephasing points at 750 km, 0.035 N (thesis 5.1.2 geometry).
# Includes the free-drift point (da = 0, D = 0: converged, delta-v 0, no burns) and
# D = 30 km, far beyond the reach at this thrust (infeasible).
base: ../configs/rephasing-750km.yaml
axes:
  - name: delta_a_m
    values: [0, 100]
  - name: delta_dlambda_m
    values: [0, 1000, 30000]
output: ../results/smoke.h5
