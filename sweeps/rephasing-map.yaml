# Thesis 5.1.2: the rephasing cost map at 750 km altitude, 0.035 N (1.0e-4 m/s^2 at 350 kg).
# Propellant over da (both ends of the transfer) and D = change of dlambda in two orbits.
# The free change D_free = -6 pi da (no thrust) runs diagonally through the map; the
# reach limit (about |D - D_free| < 9.5 km at this thrust) bounds the feasible band on
# both sides, and the points beyond it are `infeasible` with their min_thrust_N.
# 41 x 161 = 6601 points (the README's main job; its time: the README's Performance).
# sweeps/overnight-map.yaml is finer.
base: ../configs/rephasing-750km.yaml
axes:
  - name: delta_a_m
    linspace: {start: -200, stop: 200, num: 41}
  - name: delta_dlambda_m
    linspace: {start: -16000, stop: 16000, num: 161}
output: ../results/rephasing-map.h5
