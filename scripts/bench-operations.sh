#!/usr/bin/env bash
# The cost of the operations constraints on the thesis cases (README, "Flyable plans"):
# for each case and each limit, the solve time with and without it, the penalty and the
# outcome. Usage: scripts/bench-operations.sh [BUILD_DIR]   (uses BUILD_DIR/roeopt)
# Timings are wall times of one solve each (solve_time_s): run on an idle machine.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
roeopt=${1:-$here/build}/roeopt
py=/usr/bin/python3
printf '%-24s %-28s %10s %10s %7s %12s %s\n' case limit plain_s ops_s ratio penalty_mps status
for c in case-b-planar-12.7 case-b-planar-25.4 case-b-planar-31.8 case-c-3d-12.7 case-c-3d-25.4 case-c-3d-50.9 \
  case-a-rephasing-750km; do
  plain=$("$roeopt" solve "$here/configs/$c.yaml" --json | "$py" -c 'import json,sys; print(json.load(sys.stdin)["solve_time_s"])')
  for limit in operations.min_burn_s=300 operations.min_coast_s=3300 operations.max_burn_s=1000; do
    "$roeopt" solve "$here/configs/$c.yaml" --set "$limit" --json 2>/dev/null | "$py" -c '
import json, sys
d = json.load(sys.stdin)
plain = float(sys.argv[3])
pen = d["penalty_mps"]
print("%-24s %-28s %10.4f %10.4f %7.1f %12s %s" % (sys.argv[1], sys.argv[2], plain, d["solve_time_s"],
      d["solve_time_s"] / plain, "%.3g" % pen if pen is not None else "-", d["status"]))' "$c" "$limit" "$plain" || true
  done
done
