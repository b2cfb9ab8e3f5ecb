#!/usr/bin/env bash
# windAroundBuildings decomposed (3 binary processors, ../shared/testdata; skipped when absent):
# cfdtiles-preprocess-mpi on 2 and 3 ranks (1 and 2 threads each) gives the serial build's
# tiles.pack and tiles.idx byte for byte.
#   mpi_wind_test.sh BIN_DIR TESTDATA_DIR
set -euo pipefail
BIN=$(cd "$1" && pwd)
TAR="$2/windAroundBuildings-decomposed.tar.zst"
[ -f "$TAR" ] || { echo "SKIP: $TAR absent"; exit 77; }
. "$(dirname "$0")/mpi_env.sh"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"
tar --zstd -xf "$TAR"
C=windAroundBuildings-decomposed
opts=(--region-size 50 --max-lod 4 --fields p,U --quiet)
"$BIN/cfdtiles-preprocess" build "$C" serial "${opts[@]}" --threads 2 >/dev/null
for run in "2 1" "3 2"; do
  set -- $run
  mpi_run "$1" build "$C" "np$1" "${opts[@]}" --threads "$2" >"np$1.log" 2>&1 || { cat "np$1.log"; exit 1; }
  cmp serial/tiles.pack "np$1/tiles.pack" && cmp serial/tiles.idx "np$1/tiles.idx" ||
    { echo "FAIL: np $1 differs from the serial build"; exit 1; }
  echo "ok: np $1, threads $2 identical"
done
