#!/usr/bin/env bash
# What the Earth's shadow costs: solves of case B at i = 98 deg with and without the
# shadow at six RAANs (roeopt_bench_eclipse), then the RAAN sweep with and without it
# (sweeps/eclipse-raan.yaml, -off.yaml), a map over the target (74 points: both
# thrusts, d-lambda_f from -5500 to -4500 m) of the same config with and without it, and
# today's Keplerian map of case B (sweeps/thrust-trade-2d.yaml), on one core: each sweep's
# time and time a point, and the RAAN sweep's cost a point against its shadow-free twin's
# and the Keplerian map's.
# Usage: [RUNS=N] scripts/bench-eclipse.sh [BUILD_DIR]   (default: build; each sweep's best of N runs, 3)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
[ -x "$build/roeopt_bench_eclipse" ] && [ -x "$build/roeopt" ] ||
  cmake --build "$build" --target roeopt_bench_eclipse roeopt -j2 >/dev/null
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); pinned to core 0"
cd "$here"
OMP_NUM_THREADS=1 taskset -c 0 "$build/roeopt_bench_eclipse" configs/eclipse-case-b-98deg.yaml 0 45 120 135 150 180
echo
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
# The target map: the shipped config as its base, and the same without its eclipse block.
cp configs/eclipse-case-b-98deg.yaml "$scratch/base-on.yaml"
sed -e '/^eclipse:/,$d' configs/eclipse-case-b-98deg.yaml >"$scratch/base-off.yaml"
for shadow in on off; do
  cat >"$scratch/target-map-$shadow.yaml" <<EOF
base: base-$shadow.yaml
axes:
  - name: deputy.thrust_N
    values: [0.035, 0.070]
  - name: maneuver.roe_final_m[1]
    linspace: {start: -5500, stop: -4500, num: 37}
output: target-map-$shadow.h5
EOF
done
runs=${RUNS:-3}
echo "sweeps, best of $runs runs, solve time as roeopt sweep reports it:"
declare -A per_point
for sweep in sweeps/eclipse-raan.yaml sweeps/eclipse-raan-off.yaml "$scratch/target-map-on.yaml" \
  "$scratch/target-map-off.yaml" sweeps/thrust-trade-2d.yaml; do
  best=""
  points=""
  for ((run = 1; run <= runs; ++run)); do
    line=$(OMP_NUM_THREADS=1 taskset -c 0 "$build/roeopt" sweep "$sweep" --threads 1 --out "$scratch/out.h5" \
      --force --progress none 2>&1)
    t=$(sed -n 's/.*solved now in \([0-9.]*\) s.*/\1/p' <<<"$line")
    points=$(sed -n 's/.*: \([0-9]*\) points (.*/\1/p' <<<"$line")
    if [ -z "$best" ] || awk "BEGIN{exit !($t < $best)}"; then best=$t; fi
  done
  name=$(basename "$sweep")
  per_point[$name]=$(awk "BEGIN{printf \"%.3f\", 1000 * $best / $points}")
  echo "  $name: $best s, $points points, ${per_point[$name]} ms a point"
done
raan=${per_point[eclipse-raan.yaml]}
awk -v r="$raan" -v off="${per_point[eclipse-raan-off.yaml]}" -v map="${per_point[thrust-trade-2d.yaml]}" 'BEGIN {
  printf "RAAN sweep: %.3f ms a point, %.2f x its twin (%.3f ms), %.2f x thrust-trade-2d (%.3f ms)\n", r, r / off, off, r / map, map }'
