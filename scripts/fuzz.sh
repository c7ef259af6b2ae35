#!/usr/bin/env bash
# Runs every libFuzzer harness of tests/fuzz for SECONDS each (default 60), building
# them first if needed (CMake preset asan: clang, ASan + UBSan, build-asan/). Exits
# non-zero if any harness finds something (a crash, sanitizer report, leak, unexpected
# exception, an input over -timeout seconds or -rss_limit_mb of memory); the input is
# left as build-asan/fuzz/<harness>/crash-* (or leak-, timeout-, oom-). To keep it as a
# regression test, copy it to tests/fuzz/regressions/<harness>/ (the ctest
# fuzz_regressions replays that directory in every build).
#
#   scripts/fuzz.sh 60                 # all harnesses, 60 s each
#   scripts/fuzz.sh 600 journal table  # only these
#
# A finding inside HDF5 itself (tests/fuzz/hdf5-bugs) is reported, not failed, and the
# harness restarted until SECONDS have passed ("ok+2hdf5": two such restarts).
#
# New inputs that raise coverage go to build-asan/fuzz/<harness>/corpus (not committed);
# the committed seeds in tests/fuzz/corpus/<harness> are read, never written.
set -euo pipefail

# The stack frames of the report that starts at the line matching START (sed's basic
# regex) and ends at END (default: a blank line), without the tools' own: libFuzzer, the
# sanitizers and their interceptors (the harness binary plus an offset, with no source
# line: every frame of roeopt's own code has one), and glibc, its abort path included
# (raise, abort, __stack_chk_fail, shown with glibc's source paths). The first line left
# is the innermost frame of the code that failed.
report_frames() {
  local log="$1" start="$2" end="${3:-^$}"
  sed -n "/$start/,/$end/p" "$log" | grep -E '^ +#[0-9]+ ' |
    grep -v -E '__interceptor_|__asan|__sanitizer|fuzzer::|libclang_rt|libc.so|libpthread|linux-vdso' |
    grep -v -E '\(/[^ ]*/fuzz_[a-z_]+\+0x[0-9a-f]+\)' |
    grep -v -E ' in [A-Za-z_0-9]+ (nptl|signal|stdlib|libio|debug)/' || true
}
# Whether that innermost frame is in libhdf5 (sed, not head: it reads all its input, so
# nothing upstream meets a closed pipe under pipefail).
innermost_in_hdf5() { report_frames "$@" | sed -n 1p | grep -q libhdf5; }

cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
harnesses=("$@")
[ ${#harnesses[@]} -gt 0 ] || harnesses=(case_config sweep_config set_path journal table)
case "$seconds" in '' | *[!0-9]*) echo "usage: scripts/fuzz.sh SECONDS [HARNESS...]" >&2; exit 2 ;; esac

[ -f build-asan/CMakeCache.txt ] || cmake --preset asan >/dev/null
cmake --build build-asan -j2 --target $(printf 'fuzz_%s ' "${harnesses[@]}") >/dev/null

export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=0}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
# Leaks inside HDF5's own error paths, each explained there.
export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$(pwd)/tests/fuzz/lsan.supp:print_suppressions=0}"
root="$(pwd)"
# One harness for SECONDS: its summary line to $work/summary, its findings to $work/findings,
# and its exit status (0, or 1 on a finding).
fuzz_one() {
  local h="$1"
  local work="$root/build-asan/fuzz/$h"
  mkdir -p "$work/corpus" "$root/tests/fuzz/regressions/$h"
  local log="$work/fuzz.log" status=0 extra=() asan result hdf5_bugs runs_total left run_result runs frames cov start
  [ -f "$root/tests/fuzz/$h.dict" ] && extra+=(-dict="$root/tests/fuzz/$h.dict")
  # HDF5 has no frame pointers: only the slow unwinder sees the frames that lsan.supp names.
  asan="$ASAN_OPTIONS"
  [ "$h" = table ] && asan="$asan:fast_unwind_on_malloc=0"
  start=$(date +%s)
  # A finding inside HDF5 itself ends a libFuzzer run, and the table harness meets one
  # within seconds; such a run is restarted from the grown corpus (its mutations take
  # another path) until SECONDS have passed, so that the reader is fuzzed for the whole
  # time. At most 100 restarts.
  result=ok
  hdf5_bugs=0
  runs_total=0
  while :; do
    left=$(( seconds - ($(date +%s) - start) ))
    [ "$left" -ge 1 ] || break
    # -timeout: no single input may take 10 s; -malloc_limit_mb: no allocation may take
    # 2 GiB, nor -rss_limit_mb the process.
    if ASAN_OPTIONS="$asan" "$root/build-asan/fuzz_$h" -max_total_time="$left" -timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=2048 \
        -print_final_stats=1 -artifact_prefix="$work/" ${extra[@]+"${extra[@]}"} \
        "$work/corpus" "$root/tests/fuzz/corpus/$h" "$root/tests/fuzz/regressions/$h" >"$log" 2>&1; then
      run_result=ok
    else
      run_result=FINDING
      # A hang inside HDF5 itself (tests/fuzz/hdf5-bugs/README.md): the innermost frame
      # below libFuzzer's alarm handler is in libhdf5. Reported, not failed: not ours to fix.
      if grep -q '^ALARM: working on the last Unit' "$log" &&
         innermost_in_hdf5 "$log" '^ALARM: working on the last Unit'; then
        run_result=hdf5-bug
      # A memory error inside HDF5 itself (any AddressSanitizer report whose innermost
      # frame, below the sanitizer's interceptors, is in libhdf5: a SIGBUS in
      # H5T__bit_copy, an overlapping memcpy in H5HG_read, a 1 TB malloc in H5C_protect
      # from a corrupt local heap's size, a strdup past a corrupt attribute's name in
      # H5Aexists_by_name, on corrupt tables), the same: reported, kept in
      # tests/fuzz/hdf5-bugs, not failed. The sanitizer's interceptors (malloc, strdup,
      # memcpy, ...) are linked into the harness, so they show as the harness binary plus
      # an offset, with no source line: every frame of roeopt's own code has one.
      elif grep -q -E 'ERROR: AddressSanitizer: ' "$log" && innermost_in_hdf5 "$log" 'ERROR: AddressSanitizer: '; then
        run_result=hdf5-bug
      # A stack smashed inside HDF5 (glibc's canary check aborts: "stack smashing
      # detected", libFuzzer's "deadly signal"): the innermost frame below libFuzzer's
      # handler and glibc's abort path (raise, abort, __stack_chk_fail, shown with their
      # glibc source paths) is in libhdf5, as H5T__bit_get_d on a corrupt type
      # (tests/fuzz/hdf5-bugs). Reported, not failed.
      elif grep -q -E 'ERROR: libFuzzer: deadly signal' "$log" &&
           innermost_in_hdf5 "$log" 'ERROR: libFuzzer: deadly signal'; then
        run_result=hdf5-bug
      # An allocation over -malloc_limit_mb made by HDF5 while it reads a file's metadata
      # (the innermost frame below libFuzzer's malloc hook and the allocator is in
      # libhdf5, and no frame is H5Dread or H5Aread): HDF5 sizing a buffer by a corrupt
      # header, as a local heap's 4 GB size in H5HL_protect, which no public call can
      # check first. Reported, not failed. An allocation inside H5Dread or H5Aread stays a
      # finding: those buffers follow the types and extents that roeopt checks before
      # reading (a 2.7 GB float type once got through, tests/fuzz/regressions/table);
      # except inside H5T__conv_vlen, which sizes each variable-length string by the
      # file's heap entry, not by a buffer of roeopt's (hdf5-bugs, alloc-3GB-...).
      elif grep -q -E 'ERROR: libFuzzer: out-of-memory \(malloc\(' "$log" &&
           frames=$(report_frames "$log" 'ERROR: libFuzzer: out-of-memory (malloc(' '^SUMMARY') &&
           printf '%s\n' "$frames" | sed -n 1p | grep -q libhdf5 &&
           { ! printf '%s\n' "$frames" | grep -q -E ' in (H5Dread|H5Aread) ' ||
             printf '%s\n' "$frames" | grep -q -E ' in H5T__conv_vlen '; }; then
        run_result=hdf5-bug
      # The table harness's resident memory growing past -rss_limit_mb over many inputs
      # (not one allocation: -malloc_limit_mb catches that, as "malloc(N)"): HDF5 1.10
      # leaks its file structures and metadata cache on some corrupt files (LeakSanitizer
      # sees them only in the frames tests/fuzz/lsan.supp names; any leak of ours would be
      # reported as a leak). Measured: one run reached 2 GB after 26 inputs, each under
      # 60 MB alone. roeopt reads tables in a child process that exits, so nothing
      # accumulates there; the run is restarted like an HDF5 finding.
      elif [ "$h" = table ] && grep -q -E 'ERROR: libFuzzer: out-of-memory \(used: ' "$log"; then
        run_result=hdf5-bug
      fi
    fi
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
    runs_total=$(( runs_total + ${runs:-0} ))
    if [ "$run_result" = hdf5-bug ]; then
      hdf5_bugs=$(( hdf5_bugs + 1 ))
      grep -E 'SUMMARY' "$log" | head -1 >&2 || true
      [ "$hdf5_bugs" -lt 100 ] && continue
      break
    fi
    [ "$run_result" = ok ] || { result=FINDING; status=1; }
    break
  done
  [ "$result" = ok ] && [ "$hdf5_bugs" -gt 0 ] && result="ok+${hdf5_bugs}hdf5"
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 || true)
  printf '%-13s %-8s %4ss  %10s executions  %s\n' "$h" "$result" "$(( $(date +%s) - start ))" "$runs_total" "$cov" \
    >"$work/summary"
  if [ "$result" = FINDING ]; then
    grep -E 'ERROR|SUMMARY|unexpected exception|Test unit written' "$log" | head -20 >>"$work/findings" || true
  fi
  return $status
}

# The harnesses run FUZZ_JOBS at a time (default: the machine's cores), each for the whole
# SECONDS: two cores fuzz two harnesses in the time of one, each as long as alone.
jobs="${FUZZ_JOBS:-$(nproc)}"
case "$jobs" in '' | *[!0-9]* | 0) echo "scripts/fuzz.sh: FUZZ_JOBS must be a positive integer" >&2; exit 2 ;; esac
for h in "${harnesses[@]}"; do
  mkdir -p "$root/build-asan/fuzz/$h"
  rm -f "$root/build-asan/fuzz/$h/summary" "$root/build-asan/fuzz/$h/findings"
done
status=0
running=0
for h in "${harnesses[@]}"; do
  if [ "$running" -ge "$jobs" ]; then
    wait -n || status=1
    running=$((running - 1))
  fi
  fuzz_one "$h" 2>"$root/build-asan/fuzz/$h/stderr" &
  running=$((running + 1))
done
while [ "$running" -gt 0 ]; do
  wait -n || status=1
  running=$((running - 1))
done
# In the harnesses' order, whatever order they finished in.
for h in "${harnesses[@]}"; do
  work="$root/build-asan/fuzz/$h"
  cat "$work/summary" 2>/dev/null || { echo "$h: no summary (the harness's run died: $work/stderr)"; status=1; }
  cat "$work/stderr" "$work/findings" >&2 2>/dev/null || true
done
exit $status
