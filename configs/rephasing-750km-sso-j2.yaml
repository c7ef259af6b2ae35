# Rephasing at 750 km altitude on a sun-synchronous chief (i = 98.4 deg), planned with the
# J2 mean-ROE plant (model.md sec. 10): the base of sweeps/sso-j2-map.yaml. Otherwise the
# geometry of configs/rephasing-750km.yaml (da kept, dlambda changed by D over 2 revolutions).
chief:
  altitude_km: 750
  eccentricity: 0
  inclination_deg: 98.4
deputy:
  mass_kg: 350
  isp_s: 762.6568
  thrust_accel_mps2: 1.0e-4    # 0.035 N at 350 kg
maneuver:
  revolutions: 2
  roe_initial_m: [100, 0, 0, 0]
  roe_final_m: [100, 1000, 0, 0]
model: j2
