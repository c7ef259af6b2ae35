# Rephasing at 750 km altitude (thesis 5.1): the geometry of case A (da = 100 m, D = 1000 m),
# used as the base of the 5.1.2 cost-map sweeps (override maneuver.roe_*_m to vary da and D).
chief:
  altitude_km: 750             # a = 7128.137 km
  eccentricity: 0
  inclination_deg: 0
deputy:
  mass_kg: 350
  isp_s: 762.6568
  thrust_accel_mps2: 1.0e-4    # 0.035 N at 350 kg
maneuver:
  revolutions: 2
  # a_c [da, dlambda, dex, dey]: da = 100 m kept, dlambda changed by D = 1000 m. The thesis's
  # eq. 146 prints a 5-entry vector (a misprint); the planar 4-vector is meant.
  roe_initial_m: [100, 0, 0, 0]
  roe_final_m: [100, 1000, 0, 0]
