# Case B, thesis 5.2.1, planar rendezvous, with the label "12.7 mN" taken literally as
# newtons (3.63e-5 m/s^2 at 350 kg). Expected: infeasible (even thrusting for the whole two
# revolutions falls short), reported with its minimum feasible thrust min_thrust_N.
chief:
  semi_major_axis_km: 7121
  eccentricity: 0.001          # kept for the record; the model is near-circular (model.md sec. 3)
  inclination_deg: 80
  raan_deg: 0
  arg_perigee_deg: 0
  mean_anomaly_deg: 0
deputy:
  mass_kg: 350
  isp_s: 762.6568
  thrust_N: 0.0127
maneuver:
  revolutions: 2
  roe_initial_m: [50, -10000, 230, -50]
  roe_final_m: [0, -5000, 150, 0]
