# Case C, thesis 5.2.2 (Table 7), 3D rendezvous (a_c ddi = 90 m, Psi = 1 deg), thrust label "25.4 mN".
# The thesis labels thrust levels in "mN" but the label is the acceleration in units of
# mu/a_c^2 times 1e6 (thesis-cases.md, "The thrust labels are not newtons").
# Label 25.4 -> 2.0e-4 m/s^2 = 70.0 mN at 350 kg. Thesis: delta-v 0.4162 m/s, propellant 0.0195 kg.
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
  thrust_accel_mps2: 2.0e-4   # 0.070 N at 350 kg
maneuver:
  revolutions: 2
  roe_initial_m: [50, -10000, 230, -50, 0, 0]
  roe_final_m: [0, -5000, 150, 0, 89.986, 1.571]
