#!/usr/bin/env bash
# Where the shadowed RAAN sweep's instructions go: sweeps/eclipse-raan.yaml, its
# shadow-free twin sweeps/eclipse-raan-off.yaml and today's Keplerian map of case B
# (sweeps/thrust-trade-2d.yaml) under callgrind on one thread. For each: the solve
# phase (sweep_runner::run, inclusive) a point, its parts a point (the verification, the
# minimum thrust, the exact search's Newton, the certificate, the companion's
# construction, every shooting evaluation), the shooting map's Jacobian evaluations
# (calls of quadrature_impl<true>) and the sweep's Newton iterations.
# Usage: scripts/callgrind-eclipse.sh [BUILD_DIR]   (default: build; a few minutes)
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
[ -x "$build/roeopt" ] || cmake --build "$build" --target roeopt -j2 >/dev/null
command -v valgrind >/dev/null || { echo "callgrind-eclipse.sh: valgrind is not installed" >&2; exit 1; }
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT
cd "$here"
echo "build: $build; machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //'); load $(cut -d' ' -f1-3 /proc/loadavg)"
printf '%-22s %6s %10s %8s %8s %8s %8s %8s %8s %8s %6s %6s\n' sweep points "solve/pt" verify minthr newton certify compan shoot "" jacob iters
for sweep in eclipse-raan eclipse-raan-off thrust-trade-2d; do
  OMP_NUM_THREADS=1 valgrind --tool=callgrind --callgrind-out-file="$scratch/$sweep.cg" "$build/roeopt" sweep \
    "sweeps/$sweep.yaml" --threads 1 --out "$scratch/$sweep.h5" --force --progress none >"$scratch/$sweep.log" 2>&1
  points=$(sed -n 's/.*: \([0-9]*\) points (.*/\1/p' "$scratch/$sweep.log")
  /usr/bin/python3 - "$scratch/$sweep.cg" "$scratch/$sweep.h5" "$sweep" "$points" <<'EOF'
import re, subprocess, sys
import h5py
cg, h5, name, points = sys.argv[1], sys.argv[2], sys.argv[3], int(sys.argv[4])
text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--tree=calling", cg], capture_output=True,
                      text=True).stdout
def inclusive(pattern):
    # the function's own (starred) line: its inclusive count
    best = 0
    for line in text.splitlines():
        m = re.match(r"\s*([\d,]+) \([ .\d%]+\)  \*  \S*?" + pattern, line)
        if m: best = max(best, int(m.group(1).replace(",", "")))
    return best
def calls(pattern):
    n = 0
    for line in text.splitlines():
        if re.match(r"\s*[\d,]+ \([ .\d%]+\)  >   \S*?" + pattern, line):
            m = re.search(r"\(([\d,]+)x\)", line)
            if m: n += int(m.group(1).replace(",", ""))
    return n
solve = inclusive(r"roeopt::sweep::sweep_runner::run\(roeopt::sweep::runner_callbacks const&, roeopt::sweep::runner_options const&\) \[")
parts = [inclusive(p) for p in [r"roeopt::verify\(", r"roeopt::convex_companion::minimum_thrust\(",
                                 r"roeopt::solve_steps::search_exact\(", r"roeopt::certify\(",
                                 r"roeopt::convex_companion::convex_companion\(", r"roeopt::shooting_problem::evaluate\("]]
jacobians = calls(r"roeopt::shooting_evaluation roeopt::shooting_problem::quadrature_impl<true>")
iterations = int(h5py.File(h5, "r")["points"]["iterations"][:].sum())
m = lambda x: f"{x / points / 1e6:.2f}M"
print(f"{name:<22} {points:6d} {m(solve):>10} " + " ".join(f"{m(p):>8}" for p in parts) +
      f" {'':>8} {jacobians / points:6.2f} {iterations:6d}")
EOF
done
echo "(a point: instructions over the sweep's points; jacob: Jacobian evaluations a point; iters: the sweep's Newton iterations)"
