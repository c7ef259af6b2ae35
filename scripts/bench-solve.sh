#!/usr/bin/env bash
# Time per cold and per warm-started solve of the thesis cases, on one core.
# Usage: scripts/bench-solve.sh [BUILD_DIR]   (default: build)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
[ -x "$build/roeopt_bench_solve" ] && [ -x "$build/roeopt_bench_residual" ] ||
  cmake --build "$build" --target roeopt_bench_solve roeopt_bench_residual -j2 >/dev/null
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); pinned to core 0"
cd "$here"
cases=(configs/case-a-rephasing-750km.yaml
  configs/case-b-planar-12.7.yaml configs/case-b-planar-25.4.yaml configs/case-b-planar-31.8.yaml
  configs/case-c-3d-12.7.yaml configs/case-c-3d-25.4.yaml configs/case-c-3d-50.9.yaml)
OMP_NUM_THREADS=1 taskset -c 0 "$build/roeopt_bench_solve" "${cases[@]}"
echo
echo "one evaluation of the shooting map (semi-analytic core, and the Odeint cross-check):"
OMP_NUM_THREADS=1 taskset -c 0 "$build/roeopt_bench_residual" "${cases[@]}"
