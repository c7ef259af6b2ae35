# Thesis sec. 3.3.1 on case B's transfer (configs/power-case-b.yaml): the payload over
# power and specific impulse. Each point's thrust is 2 eta_e P / (g0 Isp) (eq. 86), so the
# grid's upper-right corner is beyond the reach limit (T_min = 0.01746 N: infeasible rows)
# and the payload m0 - m_p - alpha P (eq. 87; alpha = 0.01 kg/W) is the table's payload_kg.
description: case B payload over power and Isp (thesis 3.3.1)
base: ../configs/power-case-b.yaml
axes:
  - name: deputy.power_W
    logspace: {start: 100, stop: 1000, num: 13}
  - name: deputy.isp_s
    logspace: {start: 300, stop: 6000, num: 49}
output: ../results/power-isp-map.h5
