#!/usr/bin/env bash
# The cost of the operations constraints on the thesis cases (README, "Flyable plans"):
# for each case and each limit, the thread CPU time of the unconstrained and of the
# constrained solve (in turn, REPEATS pairs: the medians), their ratio (the median of the
# pairs' ratios), the penalty and the outcome
# (tests/bench/operations_bench.cpp). Usage: scripts/bench-operations.sh [BUILD_DIR] [REPEATS
# [CASE LIMIT...]]: with CASE and LIMITs, that case under each limit instead of the 35 pairs.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
echo "machine: $(nproc) cores, $(lscpu | sed -n 's/^Model name: *//p' | head -1); load average $(cut -d' ' -f1-3 /proc/loadavg)"
"$build/roeopt_bench_operations" "${2:-5}" "${@:3}"
