#!/usr/bin/env bash
# The full sun-synchronous J2 rephasing map (sweeps/sso-j2-map.yaml, 6601 points), plain
# and refined in J2 truth, and the same map with model: keplerian for comparison: prints
# each run's counts, user CPU time and wall time, the J2 map's user CPU over the Keplerian
# map's (the cost of a J2 point against a Keplerian one), and exits 1 if any point is
# `failed`.
# Usage: scripts/sso-j2-map-check.sh [BUILD_DIR] [THREADS]   (defaults: build, 2)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
threads=${2:-2}
[ -x "$build/roeopt" ] || cmake --build "$build" --target roeopt -j2 >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); $threads threads"
# The Keplerian twin: the same base with model: keplerian.
sed 's/^model: j2/model: keplerian/' "$here/configs/rephasing-750km-sso-j2.yaml" >"$work/sso-keplerian.yaml"
sed "s#^base: .*#base: $work/sso-keplerian.yaml#" "$here/sweeps/sso-j2-map.yaml" >"$work/sso-keplerian-map.yaml"
status=0
run() {  # label sweep-file extra-flags...
  local label=$1 sweep=$2
  shift 2
  local log="$work/$label.log" code=0
  /usr/bin/time -f "cpu %U s user, %e s wall" "$build/roeopt" sweep "$sweep" --threads "$threads" \
    --out "$work/$label.h5" --progress none "$@" >"$log" 2>&1 || code=$?
  printf '%-22s %s; %s\n' "$label" "$(grep -o '([^)]*failed [0-9]*)' "$log" | tail -1)" "$(grep '^cpu' "$log")"
  grep '^cpu' "$log" | awk '{print $2}' >"$work/$label.cpu"
  if [ "$code" -ne 0 ] || ! grep -q 'failed 0)' "$log"; then
    status=1
    grep -v '^cpu' "$log" | tail -3
  fi
}
run j2 "$here/sweeps/sso-j2-map.yaml"
run j2-refined-in-j2 "$here/sweeps/sso-j2-map.yaml" --truth j2 --refine
run keplerian "$work/sso-keplerian-map.yaml"
awk -v j2="$(cat "$work/j2.cpu")" -v kep="$(cat "$work/keplerian.cpu")" \
  'BEGIN { printf "J2 / Keplerian user CPU on the same map: %.2f\n", j2 / kep }'
exit $status
