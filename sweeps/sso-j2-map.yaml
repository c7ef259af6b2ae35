# The rephasing cost map of sweeps/rephasing-map.yaml (41 x 161 = 6601 points, da in
# [-200, 200] m, D in [-16, 16] km) on a sun-synchronous chief (98.4 deg at 750 km) planned
# with model: j2 (configs/rephasing-750km-sso-j2.yaml). The free drift D_free(da), where
# the required change vanishes, comes from the J2 plant's own transition matrix, not
# from -6 pi da. Every feasible point converges, plain and with --truth j2 --refine
# (README, "Known limitations"; scripts/sso-j2-map-check.sh checks both).
base: ../configs/rephasing-750km-sso-j2.yaml
axes:
  - name: delta_a_m
    linspace: {start: -200, stop: 200, num: 41}
  - name: delta_dlambda_m
    linspace: {start: -16000, stop: 16000, num: 161}
output: ../results/sso-j2-map.h5
