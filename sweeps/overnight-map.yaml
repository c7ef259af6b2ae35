# The rephasing map of sweeps/rephasing-map.yaml on a 201 x 201 grid (40,401 points,
# 2 m steps in da and 160 m in D; its time: the README's Performance), on one machine or as
# a job array with scripts/slurm-sweep.sh.
base: ../configs/rephasing-750km.yaml
axes:
  - name: delta_a_m
    linspace: {start: -200, stop: 200, num: 201}
  - name: delta_dlambda_m
    linspace: {start: -16000, stop: 16000, num: 201}
output: ../results/overnight-map.h5
