#!/usr/bin/env bash
# The operations constraints near the free drift (README, "Near the free drift: fixed
# steering"): the rephasing case (configs/rephasing-750km.yaml, D_free = -1885 m in two
# revolutions at da = 100 m) with its target 1 to 185 m from the free drift, under
# min_burn_s 2, 10 and 60 s and min_coast_s 300 s: for each pair the status, the steering
# (primer or fixed_per_burn), the number of burns, a fixed-steered burn's length, the
# constrained and unconstrained delta-v; then the J2 sun-synchronous variant near its own free drift.
# Usage: scripts/near-drift-operations.sh [BUILD_DIR]
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
printf '%-8s %-8s %-10s %-15s %5s %8s %12s %16s\n' target_m min_burn status steering burns burn_s delta_v_mps unconstrained_mps
row() {  # CONFIG TARGET MIN_BURN
  "$build/roeopt" solve "$here/configs/$1" --set "maneuver.roe_final_m[1]=$2" \
    --set operations.min_burn_s=$3 --set operations.min_coast_s=300 --json 2>/dev/null |
    /usr/bin/python3 -c "
import json, sys
d = json.load(sys.stdin)
o = d['operations'] or {}
dv = d['delta_v_mps']
fixed = o.get('fixed_burn_s')
print('%-8s %-8s %-10s %-15s %5d %8s %12s %16.4g' % ('$2', '$3', d['status'], o.get('steering'), d['burn_arcs'],
      '%.4g' % fixed if fixed is not None else '-', '%.4g' % dv if dv is not None else '-', o.get('delta_v_unconstrained_mps') or float('nan')))"
}
for target in -1884 -1883 -1880 -1875 -1870 -1860 -1850 -1800 -1700; do
  for min_burn in 2 10 60; do row rephasing-750km.yaml $target $min_burn; done
done
# The same geometry planned with J2 on the sun-synchronous orbit (its unconstrained
# burns 0.11 s and 1.28 s, two each, at -1880 and -1875 m).
echo "rephasing-750km-sso-j2.yaml (model: j2)"
for target in -1880 -1875; do
  for min_burn in 10 60; do row rephasing-750km-sso-j2.yaml $target $min_burn; done
done
