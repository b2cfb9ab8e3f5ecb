#!/usr/bin/env bash
# windAroundBuildings decomposed (3 binary processors, ../shared/testdata; skipped when absent):
# cfdtiles-preprocess-mpi on 2, 3 and 4 ranks (on 4 one rank has no piece; 1 or 2 threads each)
# gives the serial build's tiles.pack and tiles.idx byte for byte; with Q and vorticity (the
# case's cellLimited gradient across the processor patches) on 2 and 4 ranks too.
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
for run in "2 1" "3 2" "4 1"; do
  set -- $run
  mpi_run "$1" build "$C" "np$1" "${opts[@]}" --threads "$2" >"np$1.log" 2>&1 || { cat "np$1.log"; exit 1; }
  cmp serial/tiles.pack "np$1/tiles.pack" && cmp serial/tiles.idx "np$1/tiles.idx" ||
    { echo "FAIL: np $1 differs from the serial build"; exit 1; }
  echo "ok: np $1, threads $2 identical"
done
/usr/bin/python3 -c 'import json,sys; sys.exit(0 if [r["pieces"] for r in json.load(open(sys.argv[1]))["build"]["ranks"]] == [0, 1, 1, 1] else 1)' \
  np4/manifest.json || { echo "FAIL: on 4 ranks the 3 pieces are not shared as 0, 1, 1, 1"; exit 1; }
dopts=(--region-size 50 --max-lod 4 --fields p,U,Q,vorticity --quiet)
"$BIN/cfdtiles-preprocess" build "$C" derived-serial "${dopts[@]}" --threads 2 >/dev/null
for np in 2 4; do
  mpi_run "$np" build "$C" "derived-np$np" "${dopts[@]}" --threads 1 >"derived-np$np.log" 2>&1 ||
    { cat "derived-np$np.log"; exit 1; }
  cmp derived-serial/tiles.pack "derived-np$np/tiles.pack" && cmp derived-serial/tiles.idx "derived-np$np/tiles.idx" ||
    { echo "FAIL: Q, vorticity on $np ranks differ from the serial build"; exit 1; }
  echo "ok: Q, vorticity on $np ranks identical"
done
