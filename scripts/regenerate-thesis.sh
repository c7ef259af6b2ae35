#!/usr/bin/env bash
# Regenerate results/thesis/ (thesis chapter 5: tables.md, README.md with the figure captions,
# and the PNG figures) from the shipped configs and sweeps.
#
# Usage: scripts/regenerate-thesis.sh [BUILD_DIR]      (default: build)
#
#   * builds roeopt in BUILD_DIR if it is not there (cmake, Release);
#   * runs every configs/case-*.yaml with `roeopt solve --json --out`, the rephasing limit
#     case (da = 100 m, D = 9200 m), `roeopt impulsive` for cases B and C (optimum, and the
#     thesis's Schema 1 times u = 0, 8.855, 12.557 rad as a fixed scheme), and the sweeps
#     sweeps/rephasing-map.yaml, sweeps/thrust-trade-2d.yaml, sweeps/thrust-trade-3d.yaml,
#     and the extension sweeps/eclipse-raan.yaml with sweeps/eclipse-raan-off.yaml, and sweeps/sso-j2-map.yaml;
#   * thesis 3.3.1: `roeopt isp-trade configs/power-case-b.yaml` and the power x Isp sweep
#     sweeps/power-isp-map.yaml;
#   * plots with scripts/plot_*.py and writes the tables with scripts/make_tables.py.
#
# Intermediate .h5/.json files go to a temporary directory (kept in $ROEOPT_THESIS_WORK if
# that is set), not into git. tables.md and README.md contain no timestamps or timings: a
# rerun gives the same files. Needs /usr/bin/python3 with numpy, h5py and matplotlib.
# Environment: ROEOPT_THESIS_OUT (default results/thesis), ROEOPT_THESIS_WORK, THREADS.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
case $build in /*) ;; *) build=$PWD/$build ;; esac
out=${ROEOPT_THESIS_OUT:-$here/results/thesis}
py=/usr/bin/python3
threads=${THREADS:-$(nproc)}

if ! "$py" -c 'import numpy, h5py, matplotlib' 2>/dev/null; then
  echo "regenerate-thesis: $py lacks numpy/h5py/matplotlib (Debian: apt-get install python3-numpy python3-h5py python3-matplotlib)" >&2
  exit 1
fi
if [ ! -x "$build/roeopt" ]; then
  echo "regenerate-thesis: building roeopt in $build" >&2
  [ -f "$build/CMakeCache.txt" ] || cmake -S "$here" -B "$build" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$build" --target roeopt -j"$(nproc)" >/dev/null
fi
roeopt=$build/roeopt

if [ -n "${ROEOPT_THESIS_WORK:-}" ]; then
  work=$ROEOPT_THESIS_WORK
  mkdir -p "$work"
else
  work=$(mktemp -d "${TMPDIR:-/tmp}/roeopt-thesis.XXXXXX")
  trap 'rm -rf "$work"' EXIT
fi
data=$work/data
mkdir -p "$data" "$out"
cd "$here"

# roeopt exits 0 when converged and 3 when infeasible (a result, reported in the tables);
# anything else is a failure of this script.
run() {
  local json=$1
  shift
  local rc=0
  "$@" >"$json" || rc=$?
  if [ "$rc" -ne 0 ] && [ "$rc" -ne 3 ]; then
    echo "regenerate-thesis: '$*' failed with exit $rc" >&2
    exit 1
  fi
}

echo "regenerate-thesis: solving the shipped cases" >&2
for cfg in configs/case-*.yaml; do
  name=$(basename "$cfg" .yaml)
  run "$data/$name.json" "$roeopt" solve "$cfg" --json --out "$data/$name.h5"
done
run "$data/case-a-limit.json" "$roeopt" solve configs/case-a-rephasing-750km.yaml \
  --set 'maneuver.roe_final_m=[100,9200,0,0]' --json --out "$data/case-a-limit.h5"

echo "regenerate-thesis: the plans flown in real dynamics (truth.md)" >&2
for name in case-a-rephasing-750km case-b-planar-12.7 case-b-planar-25.4 case-b-planar-31.8 \
  case-c-3d-12.7 case-c-3d-25.4 case-c-3d-50.9; do
  cfg=configs/$name.yaml
  truths="two-body j2"
  # Case A's chief is equatorial, where the mean/osculating map of a J2 flight is singular
  # (model.md sec. 11): roeopt refuses it (exit 65), and the table says so.
  [ "$name" = case-a-rephasing-750km ] && truths=two-body
  for truth in $truths; do
    run "$data/truth-$name-$truth.json" "$roeopt" solve "$cfg" --json --truth "$truth"
    run "$data/refined-$name-$truth.json" "$roeopt" solve "$cfg" --json --truth "$truth" --refine
  done
  run "$data/truth-$name-two-body-circular.json" "$roeopt" solve "$cfg" --json --truth two-body \
    --set chief.eccentricity=0
done
for revs in 2 15; do
  accel=1.0e-4
  [ "$revs" = 15 ] && accel=2.0e-5
  for model in keplerian j2; do
    set_args=(--set "maneuver.revolutions=$revs" --set "deputy.thrust_accel_mps2=$accel" --set "model=$model")
    run "$data/c$revs-$model-truth.json" "$roeopt" solve configs/case-c-3d-12.7.yaml --json --truth j2 "${set_args[@]}"
    run "$data/c$revs-$model-refined.json" "$roeopt" solve configs/case-c-3d-12.7.yaml --json --truth j2 --refine \
      "${set_args[@]}"
  done
  # The J2 plan with a circular chief: its miss is the linearisation's share alone.
  run "$data/c$revs-j2-truth-circular.json" "$roeopt" solve configs/case-c-3d-12.7.yaml --json --truth j2 \
    "${set_args[@]}" --set chief.eccentricity=0
done

echo "regenerate-thesis: impulsive optimum and Schema 1" >&2
run "$data/impulsive-b.json" "$roeopt" impulsive configs/case-b-planar-12.7.yaml --json --isp-s 300
run "$data/impulsive-b-schema1.json" "$roeopt" impulsive configs/case-b-planar-12.7.yaml --json --isp-s 300 \
  --arg-latitudes-rad 0,8.855,12.557
run "$data/impulsive-c.json" "$roeopt" impulsive configs/case-c-3d-12.7.yaml --json --isp-s 300

echo "regenerate-thesis: the optimal specific impulse of case B at 300 W (thesis 3.3.1)" >&2
run "$data/isp-trade-b.json" "$roeopt" isp-trade configs/power-case-b.yaml --json

have_sweep=0
if "$roeopt" sweep --help >/dev/null 2>&1; then
  have_sweep=1
  for s in rephasing-map thrust-trade-2d thrust-trade-3d power-isp-map eclipse-raan eclipse-raan-off sso-j2-map; do
    echo "regenerate-thesis: sweep sweeps/$s.yaml" >&2
    rc=0
    "$roeopt" sweep "sweeps/$s.yaml" --out "$data/$s.h5" --threads "$threads" --progress none >&2 || rc=$?
    # 3/4: some points infeasible or failed; the table is complete and the figures show them.
    if [ ! -s "$data/$s.h5" ] || { [ "$rc" -ne 0 ] && [ "$rc" -ne 3 ] && [ "$rc" -ne 4 ]; }; then
      echo "regenerate-thesis: roeopt sweep sweeps/$s.yaml failed with exit $rc" >&2
      exit 1
    fi
    [ "$rc" -eq 0 ] || echo "regenerate-thesis: sweeps/$s.yaml exited $rc (not every point converged)" >&2
  done
else
  echo "regenerate-thesis: 'roeopt sweep' is not available: cost map, cost curves and thrust trade skipped" >&2
fi

echo "regenerate-thesis: figures" >&2
rm -f "$out"/*.png
sol() { "$py" scripts/plot_solution.py "$data/$1.h5" --figure "$2" -o "$out/$3" --title "$4" >/dev/null; }
sol case-a-rephasing-750km roe case-a-roe.png "Case A, rephasing D = 1000 m"
for f in roe thrust lvlh radial; do
  sol case-a-limit "$f" "case-a-limit-$f.png" "Case A limit, D = 9200 m"
done
for f in roe thrust lvlh; do
  sol case-b-planar-12.7 "$f" "case-b-12.7-$f.png" 'Case B "12.7"'
  sol case-c-3d-12.7 "$f" "case-c-12.7-$f.png" 'Case C "12.7"'
  sol case-c-3d-50.9 "$f" "case-c-50.9-$f.png" 'Case C "50.9"'
done
sol case-c-3d-50.9 edelbaum case-c-50.9-edelbaum.png 'Case C "50.9"'
sol case-c-3d-12.7 edelbaum case-c-12.7-edelbaum.png 'Case C "12.7"'
"$py" scripts/plot_isp_trade.py -o "$out/optimal-isp.png" --isp-trade-json "$data/isp-trade-b.json" \
  --k 0.01,0.05,0.1,0.2,0.4 >/dev/null

if [ "$have_sweep" = 1 ]; then
  "$py" scripts/plot_costmap.py "$data/rephasing-map.h5" -o "$out/rephasing-costmap.png" \
    --title "Rephasing at 750 km (thesis 5.1.2)" >/dev/null
  "$py" scripts/plot_cost_curves.py "$data/rephasing-map.h5" -o "$out/rephasing-cost-curves.png" \
    --values=-200,-100,0,100,200 --title "Rephasing at 750 km (thesis 5.1.2)" >/dev/null
  "$py" scripts/plot_costmap.py "$data/sso-j2-map.h5" -o "$out/sso-j2-map.png" \
    --title "Rephasing at 750 km, sun-synchronous, model: j2" >/dev/null
  "$py" scripts/plot_thrust_trade.py "$data/thrust-trade-2d.h5" -o "$out/thrust-trade-2d.png" \
    --impulsive-json "$data/impulsive-b.json:impulsive optimum" \
    --impulsive-json "$data/impulsive-b-schema1.json:Schema 1 times" \
    --point 'thesis "12.7",0.035,0.4663,0.0218' --point 'thesis "25.4",0.070,0.3952,0.0185' \
    --point 'thesis "31.8",0.0875,0.3771,0.0176' --title "Case B, planar rendezvous" >/dev/null
  "$py" scripts/plot_thrust_trade.py "$data/thrust-trade-3d.h5" -o "$out/thrust-trade-3d.png" \
    --impulsive-json "$data/impulsive-c.json:impulsive optimum" \
    --point 'thesis "12.7",0.035,0.4884,0.0228' --point 'thesis "25.4",0.070,0.4162,0.0195' \
    --point 'thesis "50.9",0.140,0.3693,0.0173' --title "Case C, 3-D rendezvous" >/dev/null
  "$py" scripts/plot_power_map.py "$data/power-isp-map.h5" -o "$out/power-isp-map.png" \
    --isp-trade-json "$data/isp-trade-b.json" --title "Case B: payload over power and Isp (thesis 3.3.1)" >/dev/null
  "$py" scripts/plot_eclipse_raan.py "$data/eclipse-raan.h5" "$data/eclipse-raan-off.h5" \
    -o "$out/eclipse-raan.png" >/dev/null
fi

"$py" scripts/make_tables.py "$data" -o "$out/tables.md" --readme "$out/README.md" >/dev/null
"$py" scripts/make_truth_table.py "$data" -o "$out/truth.md"
echo "regenerate-thesis: wrote $out (tables.md, README.md, $(ls "$out"/*.png | wc -l) figures)" >&2
