#!/usr/bin/env bash
# What the Earth's shadow costs: solves of case B at i = 98 deg with and without the
# shadow at six RAANs (roeopt_bench_eclipse), then the RAAN sweep with and without it
# (sweeps/eclipse-raan.yaml, -off.yaml), on one core.
# Usage: scripts/bench-eclipse.sh [BUILD_DIR]   (default: build)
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
echo "the RAAN sweep (74 points), best of 3 runs, solve time as roeopt sweep reports it:"
for sweep in eclipse-raan eclipse-raan-off; do
  best=""
  for run in 1 2 3; do
    t=$(OMP_NUM_THREADS=1 taskset -c 0 "$build/roeopt" sweep "sweeps/$sweep.yaml" --threads 1 --out "$scratch/$sweep.h5" \
      --force --progress none 2>&1 | sed -n 's/.*solved now in \([0-9.]*\) s.*/\1/p')
    if [ -z "$best" ] || awk "BEGIN{exit !($t < $best)}"; then best=$t; fi
  done
  echo "  $sweep: $best s"
done
