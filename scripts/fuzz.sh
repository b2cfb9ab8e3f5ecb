#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan, build-fuzz/) and runs each for SECONDS
# (default 30) on a copy of its seed corpus. Fails on any crash, leak, timeout, OOM or
# sanitizer report; prints executions per target.
#   scripts/fuzz.sh [SECONDS] [TARGET...]
# Env: CFDTILES_FUZZ_BUILD (default build-fuzz), CFDTILES_JOBS (default nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-30}
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_foam fuzz_manifest fuzz_tile fuzz_pack fuzz_http)
build=${CFDTILES_FUZZ_BUILD:-build-fuzz}
jobs=${CFDTILES_JOBS:-$(nproc)}

# -Wno-unknown-warning-option: cmake/warnings.cmake has gcc-only -Wshadow=local.
CC=clang CXX=clang++ cmake -S . -B "$build" -DCFDTILES_FUZZ=ON -DCFDTILES_BUILD_TESTS=OFF \
  -DCFDTILES_BUILD_BENCH=OFF -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_FLAGS=-Wno-unknown-warning-option >/dev/null
cmake --build "$build" -j "$jobs" --target "${targets[@]}"

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
status=0
summary=""
for t in "${targets[@]}"; do
  work="$build/fuzz-run/$t"
  rm -rf "$work"
  mkdir -p "$work/corpus" "$work/artifacts"
  cp tests/fuzz/corpus/"$t"/* "$work/corpus/"
  echo "== $t for ${seconds}s"
  rc=0
  CFDTILES_FUZZ_SCRATCH="$work/scratch" "$build/bin/$t" "$work/corpus" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 \
    -print_final_stats=1 -artifact_prefix="$work/artifacts/" >"$work/log" 2>&1 || rc=$?
  rm -rf "$work/scratch"
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log" | tail -1)
  cov=$(grep -o 'cov: [0-9]*' "$work/log" | tail -1 | cut -d' ' -f2)
  if [ "$rc" -ne 0 ] || grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:' "$work/log"; then
    echo "FAIL $t (exit $rc); log $work/log, reproducer(s):" && ls "$work/artifacts"
    grep -E 'ERROR:|runtime error:|SUMMARY' "$work/log" | head -5
    status=1
  fi
  summary+=$(printf '%-14s %10s execs  cov %6s  %s\n' "$t" "${execs:-?}" "${cov:-?}" "$([ $rc -eq 0 ] && echo ok || echo FAIL)")$'\n'
done
echo "== fuzz summary (${seconds}s per target)"
printf '%s' "$summary"
exit $status
