#!/usr/bin/env bash
# What the Earth's shadow costs: solves of case B at i = 98 deg with and without the
# shadow at six RAANs (roeopt_bench_eclipse), then the RAAN sweep with and without it
# (sweeps/eclipse-raan.yaml, -off.yaml), a map over the target (74 points: both
# thrusts, d-lambda_f from -5500 to -4500 m) of the same config with and without it, and
# today's Keplerian map of case B (sweeps/thrust-trade-2d.yaml), on one core: each sweep's
# solve time and whole run's wall time a point (medians), and the RAAN sweep's cost a
# point (medians of the rounds' ratios) against its shadow-free twin's and the Keplerian
# map's.
# Usage: [RUNS=N] scripts/bench-eclipse.sh [BUILD_DIR]   (default: build; N rounds of the sweeps in turn, 3)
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
# Two times a sweep: the solve time roeopt sweep reports (its points' solves), and the
# whole process's wall time, which adds what a user also waits for: startup, the points'
# configs (where each shadow's timeline is computed) and the table's writing. The sweeps
# run in turn, round by round, so that a drift of the machine's speed (these sweeps take
# 0.1 s each) falls on all of them alike; each figure is the median over the rounds, and
# each ratio the median of the rounds' ratios.
sweeps=(sweeps/eclipse-raan.yaml sweeps/eclipse-raan-off.yaml "$scratch/target-map-on.yaml"
  "$scratch/target-map-off.yaml" sweeps/thrust-trade-2d.yaml)
declare -A points
: >"$scratch/times"
for ((run = 1; run <= runs; ++run)); do
  for sweep in "${sweeps[@]}"; do
    name=$(basename "$sweep" .yaml)
    started=$(date +%s.%N)
    line=$(OMP_NUM_THREADS=1 taskset -c 0 "$build/roeopt" sweep "$sweep" --threads 1 --out "$scratch/out.h5" \
      --force --progress none 2>&1)
    ended=$(date +%s.%N)
    t=$(sed -n 's/.*solved now in \([0-9.]*\) s.*/\1/p' <<<"$line")
    points[$name]=$(sed -n 's/.*: \([0-9]*\) points (.*/\1/p' <<<"$line")
    # One line a sweep and round: round, name, solve and whole-run milliseconds a point.
    awk -v r="$run" -v n="$name" -v t="$t" -v a="$started" -v b="$ended" -v p="${points[$name]}" \
      'BEGIN { printf "%d %s %.6f %.6f\n", r, n, 1000 * t / p, 1000 * (b - a) / p }' >>"$scratch/times"
  done
done
echo "sweeps, $runs rounds in turn: the median a point of the solve time roeopt sweep reports and of the whole run's wall time"
awk -v runs="$runs" '
  function median(list, n,    i, j, x, v) {  # the median of list[1..n]
    for (i = 1; i <= n; ++i) v[i] = list[i]
    for (i = 2; i <= n; ++i) for (j = i; j > 1 && v[j - 1] > v[j]; --j) { x = v[j]; v[j] = v[j - 1]; v[j - 1] = x }
    return n % 2 ? v[(n + 1) / 2] : 0.5 * (v[n / 2] + v[n / 2 + 1])
  }
  { solve[$2, $1] = $3; whole[$2, $1] = $4; if (!($2 in seen)) { seen[$2] = 1; order[++names] = $2 } }
  END {
    for (k = 1; k <= names; ++k) {
      n = order[k]
      for (r = 1; r <= runs; ++r) { s[r] = solve[n, r]; w[r] = whole[n, r] }
      printf "  %-20s solve %.3f ms a point (min %.3f), whole run %.3f ms a point (min %.3f)\n", n, median(s, runs),
        smallest(s, runs), median(w, runs), smallest(w, runs)
    }
    split("eclipse-raan-off thrust-trade-2d", others, " ")
    for (o = 1; o <= 2; ++o) {
      for (r = 1; r <= runs; ++r) {
        s[r] = solve["eclipse-raan", r] / solve[others[o], r]
        w[r] = whole["eclipse-raan", r] / whole[others[o], r]
      }
      printf "RAAN sweep against %s, a point: solve %.2f x, whole run %.2f x (medians of the %d rounds'"'"' ratios)\n",
        others[o], median(s, runs), median(w, runs), runs
    }
  }
  function smallest(list, n,    i, m) { m = list[1]; for (i = 2; i <= n; ++i) if (list[i] < m) m = list[i]; return m }
' "$scratch/times"
