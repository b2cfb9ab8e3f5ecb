#!/usr/bin/env bash
# Storage and LoD-pass benchmark: each case built twice in the same run, with predicted tiles
# (the default) and with --no-predict (every voxel stored, as format version 1 did), against
# VTK's vtkOpenFOAMReader only *reading* the same case (python3-vtk9; the peer).
#   bench/tiler/storage.sh [BUILD_DIR] [WORK_DIR]        defaults: build /tmp/cfdtiles-bench-storage
# Environment: CASES (default "thesis8m synth1m wind"), RUNS (default 1: rounds of the peer and both
# builds in turn; the best of each, and the median of the rounds' ratios), THREADS.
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

vtk_once() {
  [ "$have_vtk" = 1 ] || { echo "-"; return; }
  "$py" "$here/../read/vtk_peer.py" "$1" | awk '/^vtk read/ {print $3}'
}

# The peer and both builds in turn, RUNS rounds (the machine's speed drifts over minutes: a round
# compares what ran within seconds of each other); then the best of each and the median of the
# rounds' ratios.
rounds() {  # $1 case dir, $2 m, $3 lod, $4 case name; prints the rounds to stderr, the bests to stdout
  local dir=$1 m=$2 lod=$3 c=$4 i v b1 b2 r1=() r2=()
  : >"$work/$c.v1.runs"
  : >"$work/$c.pred.runs"
  : >"$work/$c.vtk.runs"
  for i in $(seq "$runs"); do
    v=$(vtk_once "$dir")
    b1=$(build_once "$dir" "$m" "$lod" "$work/$c-v1" --no-predict)
    b2=$(build_once "$dir" "$m" "$lod" "$work/$c-pred")
    echo "$v" >>"$work/$c.vtk.runs"
    echo "$b1" >>"$work/$c.v1.runs"
    echo "$b2" >>"$work/$c.pred.runs"
    if [ "$v" != - ]; then
      r1+=("$(awk -v a="${b1%% *}" -v b="$v" 'BEGIN {printf "%.3f", a / b}')")
      r2+=("$(awk -v a="${b2%% *}" -v b="$v" 'BEGIN {printf "%.3f", a / b}')")
    fi
    echo "  round $i: vtk ${v} s, every voxel ${b1%% *} s, predicted ${b2%% *} s" >&2
  done
  if [ ${#r2[@]} -gt 0 ]; then
    local med1 med2
    med1=$(printf '%s\n' "${r1[@]}" | sort -n | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}')
    med2=$(printf '%s\n' "${r2[@]}" | sort -n | awk '{a[NR] = $1} END {print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2}')
    echo "  median of the rounds' wall / vtk: every voxel $med1, predicted $med2" >&2
  fi
}

printf '%-9s | %-10s %7s %6s %6s %6s %6s %7s %8s | %7s %9s | %9s %9s\n' case tiles "wall s" read bin lod write \
  "RSS MiB" "pack MiB" "vtk s" "wall/vtk" "pack/v1" "dir MiB"
for c in $cases; do
  read -r dir m lod <<<"$(make_case "$c")"
  [ "$dir" = skip ] && { echo "$c: skipped (no ../shared/testdata)"; continue; }
  rounds "$dir" "$m" "$lod" "$c" 2>"$work/$c.rounds"
  vtk=$(sort -n "$work/$c.vtk.runs" | head -1)
  read -r w1 r1 p1 t1 rd1 bn1 ld1 wr1 <<<"$(sort -n "$work/$c.v1.runs" | head -1)"
  read -r w2 r2 p2 t2 rd2 bn2 ld2 wr2 <<<"$(sort -n "$work/$c.pred.runs" | head -1)"
  ratio() { [ "$2" = - ] && echo - || awk -v a="$1" -v b="$2" 'BEGIN {printf "%.2f", a / b}'; }
  printf '%-9s | %-10s %7s %6s %6s %6s %6s %7s %8s | %7s %9s | %9s %9s\n' "$c" "no-predict" "$w1" "$rd1" "$bn1" \
    "$ld1" "$wr1" "$r1" "$p1" "$vtk" "$(ratio "$w1" "$vtk")" "1.00" "$t1"
  printf '%-9s | %-10s %7s %6s %6s %6s %6s %7s %8s | %7s %9s | %9s %9s\n' "" "predicted" "$w2" "$rd2" "$bn2" \
    "$ld2" "$wr2" "$r2" "$p2" "$vtk" "$(ratio "$w2" "$vtk")" "$(ratio "$p2" "$p1")" "$t2"
  cat "$work/$c.rounds"
done
