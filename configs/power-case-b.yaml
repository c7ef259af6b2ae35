# Case B's transfer (configs/case-b-planar-12.7.yaml: thesis 5.2.1, planar, 2 revolutions
# at 7121 km) with its thrust from a power supply (thesis sec. 3.3, eqs. 85-87): 300 W to
# a thruster of 60 % efficiency at Isp 1500 s gives T = 2 (0.6) (300) / (1500 g0) =
# 24.47 mN, and a 0.01 kg/W generator (100 W/kg) weighs 3 kg. `roeopt isp-trade` finds
# the payload-maximising Isp at this power; sweeps/power-isp-map.yaml maps payload over power and Isp.
chief:
  semi_major_axis_km: 7121
  eccentricity: 0.001
  inclination_deg: 80
  raan_deg: 0
  arg_perigee_deg: 0
  mean_anomaly_deg: 0
deputy:
  mass_kg: 350
  isp_s: 1500
  power_W: 300
  efficiency: 0.6
  specific_mass_kg_per_W: 0.01
maneuver:
  revolutions: 2
  roe_initial_m: [50, -10000, 230, -50]
  roe_final_m: [0, -5000, 150, 0]
