#!/usr/bin/env bash
# Storage and LoD-pass benchmark: each case built twice in the same run, with predicted tiles
# (the default) and with --no-predict (every voxel stored, as format version 1 did), against
# VTK's vtkOpenFOAMReader only *reading* the same case (python3-vtk9; the peer).
#   bench/tiler/storage.sh [BUILD_DIR] [WORK_DIR]        defaults: build /tmp/cfdtiles-bench-storage
# Environment: CASES (default "thesis8m synth1m wind"), RUNS (default 1: best of RUNS), THREADS.
# Cases: thesis8m = 8 M target cells over the thesis' study area (4757 x 7048 x 720 m at a UTM
# offset, graded 4x in z, 30 buildings), m = 200, LoD 0-5; synth1m = 1 M target cells, 200 x 160
# x 100 m, m = 50, LoD 0-5; wind = windAroundBuildings ($CFDTILES_TESTDATA, default ../shared/testdata), m = 50, LoD 0-5.
# Goals (8 M case): build <= 1.0 x VTK's read, tiles <= half of --no-predict's, peak RSS <= 512 MiB.
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/cfdtiles-bench-storage}
cases=${CASES:-thesis8m synth1m wind}
runs=${RUNS:-1}
threads=${THREADS:-0}
here=$(cd "$(dirname "$0")" && pwd)
bin="$build/bin"
# shellcheck source=../bench_lib.sh
source "$here/../bench_lib.sh"
need_bins "$build" cfdtiles-synth cfdtiles-preprocess
mkdir -p "$work"
find_vtk_python

make_case() {  # $1 name -> prints "DIR M LOD"
  case "$1" in
    thesis8m)
      [ -d "$work/thesis8m/constant" ] || "$bin/cfdtiles-synth" "$work/thesis8m" --target-cells 8000000 \
        --size 4757.16,7048.26,720.02 --offset 500000,5700000,0 --buildings 30 --grading 1,1,4 -q >/dev/null
      echo "$work/thesis8m 200 5" ;;
    synth1m)
      [ -d "$work/synth1m/constant" ] || "$bin/cfdtiles-synth" "$work/synth1m" --target-cells 1000000 \
        --buildings 6 --refine-box auto -q >/dev/null
      echo "$work/synth1m 50 5" ;;
    wind)
      local tar
      tar="${CFDTILES_TESTDATA:-$(cd "$here/../.." && pwd)/../shared/testdata}/windAroundBuildings.tar.zst"
      [ -f "$tar" ] || { echo "skip"; return; }
      if [ ! -d "$work/wind" ]; then
        mkdir -p "$work/wind" && tar --zstd -xf "$tar" -C "$work/wind"
      fi
      echo "$work/wind/windAroundBuildings 50 5" ;;
  esac
}

# One build: prints "wall_s peak_MiB tiles_MiB total_MiB read bin lod write".
build_once() {  # $1 case dir, $2 m, $3 lod, $4 out, $5.. extra options
  local dir=$1 m=$2 lod=$3 out=$4
  shift 4
  local t
  t=$( { /usr/bin/time -f "%e %M" "$bin/cfdtiles-preprocess" build "$dir" "$out" --region-size "$m" --max-lod "$lod" \
          --threads "$threads" --force --quiet "$@" >/dev/null; } 2>&1 | tail -1)
  local pack total
  pack=$(stat -c %s "$out/tiles.pack")
  total=$(du -b -s "$out" | cut -f1)
  "$py" - "$out/manifest.json" "$t" "$pack" "$total" <<'PY'
import json, sys
m = json.load(open(sys.argv[1])); s = m["build"]["seconds"]
wall, rss = sys.argv[2].split()
print(f"{float(wall):.2f} {int(rss) / 1024:.0f} {int(sys.argv[3]) / 2**20:.1f} {int(sys.argv[4]) / 2**20:.1f} "
      f"{s['read']:.2f} {s['bin']:.2f} {s['lod']:.2f} {s['write']:.2f}")
PY
}

best() {  # best (smallest wall) of $runs builds
  for _ in $(seq "$runs"); do build_once "$@"; done | sort -n | head -1
}

vtk_read() {
  [ "$have_vtk" = 1 ] || { echo "-"; return; }
  for _ in $(seq "$runs"); do
    "$py" "$here/../read/vtk_peer.py" "$1" | awk '/^vtk read/ {print $3}'
  done | sort -n | head -1
}

printf '%-9s | %-10s %7s %6s %6s %6s %6s %7s %8s | %7s %9s | %9s %9s\n' case tiles "wall s" read bin lod write \
  "RSS MiB" "pack MiB" "vtk s" "wall/vtk" "pack/v1" "dir MiB"
for c in $cases; do
  read -r dir m lod <<<"$(make_case "$c")"
  [ "$dir" = skip ] && { echo "$c: skipped (no ../shared/testdata)"; continue; }
  vtk=$(vtk_read "$dir")
  read -r w1 r1 p1 t1 rd1 bn1 ld1 wr1 <<<"$(best "$dir" "$m" "$lod" "$work/$c-v1" --no-predict)"
  read -r w2 r2 p2 t2 rd2 bn2 ld2 wr2 <<<"$(best "$dir" "$m" "$lod" "$work/$c-pred")"
  ratio() { [ "$2" = - ] && echo - || awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }
  printf '%-9s | %-10s %7s %6s %6s %6s %6s %7s %8s | %7s %9s | %9s %9s\n' "$c" "no-predict" "$w1" "$rd1" "$bn1" \
    "$ld1" "$wr1" "$r1" "$p1" "$vtk" "$(ratio "$w1" "$vtk")" "1.00" "$t1"
  printf '%-9s | %-10s %7s %6s %6s %6s %6s %7s %8s | %7s %9s | %9s %9s\n' "" "predicted" "$w2" "$rd2" "$bn2" \
    "$ld2" "$wr2" "$r2" "$p2" "$vtk" "$(ratio "$w2" "$vtk")" "$(ratio "$p2" "$p1")" "$t2"
done
