#!/usr/bin/env bash
# Time per cold and per warm-started solve of the thesis cases, on one core.
# Usage: scripts/bench-solve.sh [BUILD_DIR]   (default: build)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
[ -x "$build/roeopt_bench_solve" ] || cmake --build "$build" --target roeopt_bench_solve -j2 >/dev/null
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); pinned to core 0"
cd "$here"
OMP_NUM_THREADS=1 taskset -c 0 "$build/roeopt_bench_solve" \
  configs/case-a-rephasing-750km.yaml \
  configs/case-b-planar-12.7.yaml configs/case-b-planar-25.4.yaml configs/case-b-planar-31.8.yaml \
  configs/case-c-3d-12.7.yaml configs/case-c-3d-25.4.yaml configs/case-c-3d-50.9.yaml
