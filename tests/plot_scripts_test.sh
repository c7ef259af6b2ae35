#!/usr/bin/env bash
# Test of the plotting scripts and the tables.md generator.
# Usage: tests/plot_scripts_test.sh BUILD_DIR     (uses BUILD_DIR/roeopt)
#
# Each plotting script runs on a small result file and must write a non-empty PNG;
# make_tables.py runs on sample JSON and must produce the expected rows, twice identically.
# Exits 77 (ctest's SKIP_RETURN_CODE: reported as skipped, not passed) with the reason
# only when the interpreter lacks numpy, h5py or matplotlib; any other problem is a
# failure (exit 1). The interpreter is /usr/bin/python3 (Debian's, which has them),
# or $ROEOPT_TEST_PYTHON.
set -u
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
roeopt=$build/roeopt
py=${ROEOPT_TEST_PYTHON:-/usr/bin/python3}
scripts=$here/scripts

if ! missing=$("$py" -c 'import numpy, h5py, matplotlib' 2>&1); then
  echo "SKIP plot test: $py cannot import numpy/h5py/matplotlib: ${missing##*$'\n'}"
  echo "(apt-get install python3-numpy python3-h5py python3-matplotlib)"
  exit 77
fi
if [ ! -x "$roeopt" ]; then
  echo "FAIL: no roeopt binary at $roeopt"
  exit 1
fi

work=$(mktemp -d "${TMPDIR:-/tmp}/roeopt-plot-test.XXXXXX")
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# Run a command that must write a non-empty PNG.
png() {
  local out=$1
  shift
  if ! "$@" >"$work/log" 2>&1; then
    fail "'$*' exited non-zero:"; sed 's/^/    /' "$work/log"
    return
  fi
  if [ ! -s "$out" ]; then
    fail "'$*' wrote no PNG at $out"
    return
  fi
  if [ "$(head -c 8 "$out" | od -An -tx1 | tr -d ' \n')" != "89504e470d0a1a0a" ]; then
    fail "$out is not a PNG"
    return
  fi
  echo "ok: $(basename "$out") ($(stat -c %s "$out") bytes)"
}

# Small result files: a planar and a 3-D solution with few trajectory samples, two tiny sweeps.
cd "$here"
"$roeopt" solve configs/case-b-planar-12.7.yaml --set output.trajectory_samples=241 \
  --out "$work/b.h5" --json >"$work/b.json" || fail "roeopt solve case B"
"$roeopt" solve configs/case-c-3d-12.7.yaml --set output.trajectory_samples=241 \
  --out "$work/c.h5" --json >"$work/c.json" || fail "roeopt solve case C"
cat >"$work/map.yaml" <<EOF
base: $here/configs/rephasing-750km.yaml
axes:
  - name: delta_a_m
    values: [-50, 0, 50]
  - name: delta_dlambda_m
    values: [-12000, -3000, 0, 3000, 12000]
output: $work/map.h5
EOF
cat >"$work/trade.yaml" <<EOF
base: $here/configs/case-b-planar-25.4.yaml
axes:
  - name: deputy.thrust_N
    logspace: {start: 0.012, stop: 0.1, num: 5}
output: $work/trade.h5
EOF
"$roeopt" sweep "$work/map.yaml" --progress none >/dev/null 2>"$work/sweep.log" || { fail "roeopt sweep (map)"; cat "$work/sweep.log"; }
"$roeopt" sweep "$work/trade.yaml" --progress none >/dev/null 2>"$work/sweep.log" || { fail "roeopt sweep (trade)"; cat "$work/sweep.log"; }
"$roeopt" impulsive configs/case-b-planar-12.7.yaml --json --isp-s 300 >"$work/imp.json" || fail "roeopt impulsive"
cat >"$work/power.yaml" <<EOF
base: $here/configs/power-case-b.yaml
axes:
  - name: deputy.power_W
    values: [200, 300]
  - name: deputy.isp_s
    logspace: {start: 500, stop: 4000, num: 4}
output: $work/power.h5
EOF
"$roeopt" sweep "$work/power.yaml" --progress none >/dev/null 2>"$work/sweep.log" || { fail "roeopt sweep (power)"; cat "$work/sweep.log"; }
"$roeopt" isp-trade configs/power-case-b.yaml --json >"$work/isp.json" || fail "roeopt isp-trade"

for f in roe thrust lvlh radial; do
  png "$work/b-$f.png" "$py" "$scripts/plot_solution.py" "$work/b.h5" --figure "$f" -o "$work/b-$f.png"
done
for f in roe thrust lvlh edelbaum safety; do
  png "$work/c-$f.png" "$py" "$scripts/plot_solution.py" "$work/c.h5" --figure "$f" -o "$work/c-$f.png"
done
png "$work/map.png" "$py" "$scripts/plot_costmap.py" "$work/map.h5" -o "$work/map.png"
png "$work/map-dv.png" "$py" "$scripts/plot_costmap.py" "$work/map.h5" -o "$work/map-dv.png" \
  --x delta_a_m --y delta_dlambda_m --quantity delta_v_mps
png "$work/curves.png" "$py" "$scripts/plot_cost_curves.py" "$work/map.h5" -o "$work/curves.png"
png "$work/trade.png" "$py" "$scripts/plot_thrust_trade.py" "$work/trade.h5" -o "$work/trade.png" \
  --impulsive-json "$work/imp.json" --point 'thesis,0.035,0.4663,0.0218'
png "$work/trade2.png" "$py" "$scripts/plot_thrust_trade.py" "$work/trade.h5" -o "$work/trade2.png" --impulsive-dv 0.308
png "$work/fig19.png" "$py" "$scripts/plot_isp_trade.py" -o "$work/fig19.png"
png "$work/fig19b.png" "$py" "$scripts/plot_isp_trade.py" -o "$work/fig19b.png" --isp-trade-json "$work/isp.json"
png "$work/power.png" "$py" "$scripts/plot_power_map.py" "$work/power.h5" -o "$work/power.png" \
  --isp-trade-json "$work/isp.json"

# Titles: the thesis label only for a thesis config at a thesis level (a user's 20 mN
# case B is not "thesis label 7.3"), the planner model and chief orbit always; the
# truth columns have labels of their own.
"$roeopt" solve configs/case-b-planar-12.7.yaml --set deputy.thrust_N=0.02 --set output.trajectory_samples=101 \
  --out "$work/b20.h5" >/dev/null || fail "roeopt solve case B at 20 mN"
if labels=$(cd "$scripts" && "$py" -c '
import sys, roeopt_plot_common as c
thesis, own = c.Solution(sys.argv[1]), c.Solution(sys.argv[2])
sweep = c.Sweep(sys.argv[3])
print(thesis.thrust_text()); print(own.thrust_text()); print(own.model_text())
print(c.model_and_chief(sweep.base)); print(c.quantity_label("truth_terminal_error_m")[0])
' "$work/b.h5" "$work/b20.h5" "$work/map.h5" 2>&1); then
  expected='T = 35.0 mN (thesis label "12.7")
T = 20.0 mN
keplerian planner; chief a = 7121 km, e = 0.001, i = 80°
keplerian planner; chief a = 7128.14 km, e = 0, i = 0°
truth miss (largest ROE component) [m]'
  if [ "$labels" = "$expected" ]; then echo "ok: thesis labels, model and chief in titles, truth labels"
  else fail "titles and labels:"; echo "$labels" | sed 's/^/    got: /'; fi
else
  fail "title helpers: $labels"
fi

# The cost map's free-drift line is the base's planner model's (J2: not the Keplerian
# -(3/2) n tf da), from the roeopt module beside the scripts.
{ printf 'model: j2\n'; cat configs/rephasing-750km.yaml; } | sed 's/inclination_deg: 0/inclination_deg: 45/' \
  >"$work/j2-base.yaml"
sed "s|base: .*|base: $work/j2-base.yaml|; s|output: .*|output: $work/j2-map.h5|" "$work/map.yaml" >"$work/j2-map.yaml"
"$roeopt" sweep "$work/j2-map.yaml" --progress none >/dev/null 2>&1 || fail "roeopt sweep (j2 map)"
if slopes=$(cd "$scripts" && PYTHONPATH=$build/python "$py" -c '
import sys, roeopt_plot_common as c, plot_costmap as p
k = [p.free_drift_line(c.Sweep(t), {})[1] for t in sys.argv[1:]]
print("%.6f %.6f" % tuple(k))
assert abs(k[0] + 1.5 * 4 * 3.141592653589793) < 1e-9, k   # Keplerian, 2 revolutions
assert abs(k[1] - k[0]) > 1e-3, k                          # J2 drifts otherwise
' "$work/map.h5" "$work/j2-map.h5" 2>&1); then
  echo "ok: free-drift slope Keplerian / J2: $slopes"
else
  fail "free-drift line: $slopes"
fi
png "$work/j2-map.png" "$py" "$scripts/plot_costmap.py" "$work/j2-map.h5" -o "$work/j2-map.png"

# Bad input: a clear error, not a traceback and not a PNG.
# A failed impulsive solve (status failed) is not drawn as the impulsive optimum.
sed 's/"status": "converged"/"status": "failed"/' "$work/imp.json" >"$work/imp-failed.json"
if "$py" "$scripts/plot_thrust_trade.py" "$work/trade.h5" -o "$work/bad-trade.png" \
  --impulsive-json "$work/imp-failed.json" >"$work/log" 2>&1; then
  fail "plot_thrust_trade.py drew a failed impulsive result"
elif grep -q Traceback "$work/log" || [ -e "$work/bad-trade.png" ]; then
  fail "plot_thrust_trade.py on a failed impulsive result: traceback or PNG"; cat "$work/log"
else
  echo "ok: plot_thrust_trade.py refuses a failed impulsive result"
fi
if "$py" "$scripts/plot_costmap.py" "$work/trade.h5" -o "$work/bad.png" >"$work/log" 2>&1; then
  fail "plot_costmap.py accepted a one-axis sweep"
elif grep -q Traceback "$work/log" || [ -e "$work/bad.png" ]; then
  fail "plot_costmap.py on a one-axis sweep: traceback or PNG"; cat "$work/log"
else
  echo "ok: plot_costmap.py refuses a one-axis sweep"
fi
if "$py" "$scripts/plot_solution.py" "$work/map.h5" -o "$work/bad2.png" >"$work/log" 2>&1; then
  fail "plot_solution.py accepted a sweep table"
else
  echo "ok: plot_solution.py refuses a sweep table"
fi

# make_tables.py on sample JSON (hand-written: the test checks the generator, not the solver).
data=$work/data
mkdir -p "$data"
solve_json() {  # name status dv prop final_mass thrust_N min_thrust terminal_error
  cat >"$data/$1.json" <<EOF
{"status": "$2", "message": "$2", "delta_v_mps": $3, "propellant_kg": $4, "final_mass_kg": $5,
 "burn_time_s": 4000.0, "thrust_N": $6, "mass_kg": 350, "min_thrust_N": $7, "terminal_error_m": $8,
 "duration_s": 11960.585909253374, "solve_time_s": 0.123}
EOF
}
solve_json case-b-planar-12.7 converged 0.46629 0.0218205 349.97818 0.035 0.0174620 2.3e-7
solve_json case-b-planar-25.4 converged 0.39520 0.0185 349.9815 0.070 0.0174620 1e-7
solve_json case-b-planar-literal-12.7mN infeasible null null null 0.0127 0.0174620 null
solve_json case-c-3d-50.9 converged 0.36370 0.0170 349.9830 0.140 0.0178500 3.5e-6
solve_json case-a-rephasing-750km converged 0.20187 0.0094467 349.99055 0.035 0.00903 1e-7
cat >"$data/impulsive-b-schema1.json" <<'EOF'
{"status": "converged", "delta_v_mps": 0.30880, "propellant_kg": 0.036735, "dual_bound_mps": 0.30880,
 "impulses": [{"time_s": 0, "arg_latitude_rad": 0, "dv_rtn_mps": [-0.0263, -0.1657, 0], "dv_mps": 0.16772, "alpha_deg": -170.983, "beta_deg": 0},
              {"time_s": 8428.1, "arg_latitude_rad": 8.855, "dv_rtn_mps": [-0.0012, 0.0084, 0], "dv_mps": 0.0085143, "alpha_deg": -7.9716, "beta_deg": 0},
              {"time_s": 11951.7, "arg_latitude_rad": 12.557, "dv_rtn_mps": [-0.0206, 0.1310, 0], "dv_mps": 0.13256, "alpha_deg": -8.9389, "beta_deg": 0}]}
EOF
cat >"$data/impulsive-b.json" <<'EOF'
{"status": "converged", "delta_v_mps": 0.30795, "propellant_kg": 0.036634, "dual_bound_mps": 0.30795,
 "impulses": [{"time_s": 0, "arg_latitude_rad": 0, "dv_rtn_mps": [0, 0, 0], "dv_mps": 0.1674, "alpha_deg": -169.8, "beta_deg": 0}]}
EOF
tables=$work/tables.md
if ! "$py" "$scripts/make_tables.py" "$data" -o "$tables" --readme "$work/README.md" >"$work/log" 2>&1; then
  fail "make_tables.py exited non-zero:"; cat "$work/log"
else
  expect() {  # a line of tables.md must contain every given fragment
    local line
    line=$(grep -F -- "$1" "$tables" | grep -F -- "$2" | grep -F -- "$3" | head -1)
    if [ -z "$line" ]; then fail "tables.md: no row with '$1' / '$2' / '$3'"; else echo "ok: row '$1 ... $3'"; fi
  }
  expect '| "12.7" | "12.7" = 35.0 mN | Δv [m/s]' '| 0.4663 | 0.4663 |' 'not newtons'
  expect '| "25.4" | "25.4" = 70.0 mN | propellant [kg]' '| 0.0185 | 0.0185 |' 'final mass 349.9815 kg'
  expect '| literal 12.7 mN |' '| infeasible |' 'minimum thrust 17.46 mN'
  expect '| literal 12.7 mN |' 'minimum thrust [mN]' '| 17.46 |'
  expect '| "50.9" | "50.9" = 140.0 mN | Δv [m/s]' '| 0.3693 | 0.3637 | -0.0056' 'did not converge'
  expect '| impulse 2 | u = 8.855 rad | \|Δv\| [m/s]' '| 0.0085 | 0.0085 |' '(+0.17%)'
  expect '| total | Schema 1 | Δv [m/s]' '| 0.3083 | 0.3088 |' '(+0.16%)'
  expect '| optimum | free times | Δv [m/s]' '| 0.3083 | 0.3080 |' 'true impulsive optimum'
  expect '| D = 1000 m | 35.0 mN | final mass [kg]' '| 349.990 | 349.991 |' '+0.001'
  expect '| "31.8" |' 'Δv [m/s]' '| not run |'
  if grep -q '0\.123' "$tables"; then fail "tables.md contains the solve time"; fi
  "$py" "$scripts/make_tables.py" "$data" -o "$work/tables2.md" >/dev/null 2>&1
  if cmp -s "$tables" "$work/tables2.md"; then echo "ok: tables.md is reproducible"; else fail "tables.md differs between two runs"; fi
  grep -q '^| figure | what it shows | thesis |' "$work/README.md" || fail "README.md has no caption table"
fi

if [ "$failures" -ne 0 ]; then
  echo "plot_scripts_test: $failures failure(s)"
  exit 1
fi
echo "plot_scripts_test: all passed"
