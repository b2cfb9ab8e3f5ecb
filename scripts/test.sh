#!/usr/bin/env bash
# Run every test: the README's test command, and what .ci/run calls.
#   scripts/test.sh            installs what is missing, builds, runs the whole suite
# Environment: CFDTILES_JOBS (default nproc); CFDTILES_SANITIZE=0 skips the ASan+UBSan build of
# the C++ suite; CFDTILES_FUZZ_SECONDS=N runs each libFuzzer target N s (default 15, 0 skips).
set -euo pipefail
cd "$(dirname "$0")/.."
jobs=${CFDTILES_JOBS:-$(nproc)}

bash scripts/setup.sh --test-deps --build-dir build -DCFDTILES_BUILD_TESTS=ON
echo "== C++ tests (ctest)"
ctest --test-dir build --output-on-failure -j "$jobs" --timeout 600

if [ -f web/package.json ]; then
  echo "== web tests (node + headless chromium)"
  (cd web && CFDTILES_BIN_DIR="$PWD/../build/bin" npm test)
fi

echo "== Python client tests (pytest; Debian's python3, which has numpy and zstandard)"
(cd python && CFDTILES_BIN_DIR="$PWD/../build/bin" /usr/bin/python3 -m pytest -q -p no:cacheprovider tests)

echo "== the README's main command, end to end (scripts/demo.sh --check)"
bash scripts/demo.sh --check

fuzz_seconds=${CFDTILES_FUZZ_SECONDS:-15}
if [ "$fuzz_seconds" != 0 ]; then
  echo "== libFuzzer targets (${fuzz_seconds} s each; clang, ASan+UBSan)"
  bash scripts/fuzz.sh "$fuzz_seconds"
fi

if [ "${CFDTILES_SANITIZE:-1}" = 1 ]; then
  echo "== ASan+UBSan build of the whole C++ suite"
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCFDTILES_SANITIZE=ON -DCFDTILES_BUILD_BENCH=OFF
  cmake --build build-asan -j "$jobs"
  ASAN_OPTIONS=detect_leaks=1 ctest --test-dir build-asan --output-on-failure -j "$jobs" --timeout 900
fi
echo "== all tests passed"
