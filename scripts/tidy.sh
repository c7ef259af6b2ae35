#!/usr/bin/env bash
# Runs clang-tidy 14 (Debian's clang-tidy-14) with .clang-tidy's checks over every
# src/**/*.cpp (and, through HeaderFilterRegex, roeopt's headers); exits 1 on any finding.
# Run by hand, not by .ci/run (about 13 min on one core).
#
# Usage: scripts/tidy.sh [BUILD_DIR]   (default: build-tidy)
#
# BUILD_DIR needs a compile database; it is configured (clang, Release,
# CMAKE_EXPORT_COMPILE_COMMANDS) and given the generated roeopt_version.hpp if it has none.
# Environment: JOBS (default 1), the files checked at once.
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build-tidy}
tidy=${CLANG_TIDY:-clang-tidy-14}
jobs=${JOBS:-1}
if [ ! -f "$build/compile_commands.json" ]; then
  cmake -S . -B "$build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON \
    -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang >/dev/null
fi
cmake --build "$build" --target roeopt_version_header >/dev/null
mapfile -t files < <(git ls-files 'src/*.cpp')
log=$(mktemp)
trap 'rm -f "$log"' EXIT
# --quiet drops the "N warnings generated" lines; a finding is an error (WarningsAsErrors).
if ! printf '%s\n' "${files[@]}" | xargs -P "$jobs" -n 1 "$tidy" -p "$build" --quiet >"$log" 2>&1; then
  grep -v -E '^[0-9]+ (warning|error)s? (generated|treated as errors?)\.?$|^Error while processing ' "$log" >&2 || true
  echo "tidy: findings above (.clang-tidy; fix them, or NOLINT(check): reason for a false positive)" >&2
  exit 1
fi
echo "tidy: ${#files[@]} files clean"
