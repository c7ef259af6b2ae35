# The rephasing map of sweeps/rephasing-map.yaml on a sun-synchronous chief (i = 98.4 deg)
# planned with model: j2. Its free drift is D_free = (-3/2 n - 7 kappa P) da tf, not the
# Keplerian -6 pi da: the band of feasible points is tilted accordingly.
# 41 x 161 = 6601 points.
base: ../configs/rephasing-750km-sso-j2.yaml
axes:
  - name: delta_a_m
    linspace: {start: -200, stop: 200, num: 41}
  - name: delta_dlambda_m
    linspace: {start: -16000, stop: 16000, num: 161}
output: ../results/sso-j2-map.h5
