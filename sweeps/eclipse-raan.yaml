# Case B on an i = 98 deg chief at 2027-03-20T12:00Z with no thrust in the conical shadow:
# cost against the chief's RAAN (the Sun's angle to the orbit plane, so the shadow
# fraction: 0.35 at RAAN 0, none near 90 deg) at the thesis's two thrusts, 0.035 and
# 0.070 N (1e-4 and 2e-4 m/s^2). The same without the shadow: sweeps/eclipse-raan-off.yaml.
base: ../configs/eclipse-case-b-98deg.yaml
axes:
  - name: deputy.thrust_N
    values: [0.035, 0.070]
  - name: chief.raan_deg
    linspace: {start: 0, stop: 180, num: 37}
output: ../results/eclipse-raan.h5
