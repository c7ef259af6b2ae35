# The rephasing geometry of configs/rephasing-750km.yaml (thesis 5.1, case A's da = 100 m,
# D = 1000 m) on a sun-synchronous chief (98.4 deg at 750 km), planned with the J2 mean-ROE
# plant: the base of sweeps/sso-j2-map.yaml. J2's secular drift moves the free drift off
# the Keplerian D_free = -6 pi da (by -7 kappa P tf da, +0.28 % of it here).
model: j2
chief:
  altitude_km: 750             # a = 7128.137 km
  eccentricity: 0
  inclination_deg: 98.4        # sun-synchronous at 750 km
deputy:
  mass_kg: 350
  isp_s: 762.6568
  thrust_accel_mps2: 1.0e-4    # 0.035 N at 350 kg
maneuver:
  revolutions: 2
  roe_initial_m: [100, 0, 0, 0]
  roe_final_m: [100, 1000, 0, 0]
