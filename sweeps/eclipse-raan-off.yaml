# sweeps/eclipse-raan.yaml without the shadow: case B (the thesis's config) on the same
# i = 98 deg chief, the same RAANs and thrusts, thrust available all the time. The
# Keplerian planner ignores i and RAAN, so each thrust gives one delta-v: the reference
# the eclipse sweep's costs are compared with.
base: ../configs/case-b-planar-12.7.yaml
axes:
  - name: chief.inclination_deg
    values: [98]
  - name: deputy.thrust_N
    values: [0.035, 0.070]
  - name: chief.raan_deg
    linspace: {start: 0, stop: 180, num: 37}
output: ../results/eclipse-raan-off.h5
