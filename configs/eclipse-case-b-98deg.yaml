# Case B (thesis 5.2.1, planar rendezvous, "12.7" = 1.0e-4 m/s^2) on a sun-synchronous-like
# i = 98 deg chief, with no thrust in the Earth's conical shadow (README, "Eclipses"). The
# epoch is the March equinox 2027 (the Sun near the equator), RAAN 0: the Sun nearly in the
# orbit plane, 35 % of the transfer in the shadow. The base of sweeps/eclipse-raan.yaml.
chief:
  semi_major_axis_km: 7121
  eccentricity: 0.001          # kept for the record; the model is near-circular (model.md sec. 3)
  inclination_deg: 98
  raan_deg: 0
  arg_perigee_deg: 0
  mean_anomaly_deg: 0
deputy:
  mass_kg: 350
  isp_s: 762.6568
  thrust_accel_mps2: 1.0e-4   # 0.035 N at 350 kg
maneuver:
  revolutions: 2
  roe_initial_m: [50, -10000, 230, -50]
  roe_final_m: [0, -5000, 150, 0]
epoch: 2027-03-20T12:00:00Z
eclipse:
  model: conical
