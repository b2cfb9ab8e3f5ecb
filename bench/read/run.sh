#!/usr/bin/env bash
# Reader benchmark: read + OpenFOAM cell centres + every field of generated cases,
# binary and ASCII twins, best of N runs each, against VTK's vtkOpenFOAMReader on the same
# files when python3-vtk9 is installed (the peer).
#   bench/read/run.sh [BUILD_DIR] [WORK_DIR] [CELLS ...]     defaults: build /tmp/cfdtiles-bench-read 1000000
# Environment: RUNS (default 7), THREADS (default: all cores).
# Goals on the 2-core machine: binary >= 5 M cells/s, ASCII >= 1 M cells/s.
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/cfdtiles-bench-read}
shift $(( $# > 2 ? 2 : $# )) || true
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(1000000)
runs=${RUNS:-7}
threads=${THREADS:-0}
bin="$build/bin"
# shellcheck source=../bench_lib.sh
source "$(dirname "$0")/../bench_lib.sh"
need_bins "$build" cfdtiles-synth cfdtiles-bench-read
mkdir -p "$work"
find_vtk_python

best() {  # best (smallest) "total" seconds of $runs runs of the reader on $1
  for _ in $(seq "$runs"); do
    "$bin/cfdtiles-bench-read" "$1" --threads "$threads" | awk '/^total/ {print $2}'
  done | sort -n | head -1
}

printf '%-22s %10s %9s %9s %8s | %9s %9s %7s\n' case cells "best s" "Mcells/s" "RSS MiB" "vtk s" "vtk Mc/s" "ratio"
for n in "${sizes[@]}"; do
  for fmt in binary ascii; do
    dir="$work/$fmt-$n"
    [ -d "$dir/constant" ] || "$bin/cfdtiles-synth" "$dir" --target-cells "$n" --buildings 6 --refine-box auto \
      --format "$fmt" -q >/dev/null
    one=$("$bin/cfdtiles-bench-read" "$dir" --threads "$threads")
    cells=$(awk '/^cells/ {print $2}' <<<"$one")
    rss=$(awk '/^peak RSS/ {print $3}' <<<"$one")
    t=$(best "$dir")
    rate=$(awk -v c="$cells" -v t="$t" 'BEGIN {printf "%.2f", c / t / 1e6}')
    vt=- vr=- ratio=-
    if [ "$have_vtk" = 1 ]; then
      # vtk: best of 3 (it is slower); "vtk read" line: seconds, then M cells/s
      vt=$(for _ in 1 2 3; do "$py" "$(dirname "$0")/vtk_peer.py" "$dir" | awk '/^vtk read/ {print $3}'; done | sort -n | head -1)
      vr=$(awk -v c="$cells" -v t="$vt" 'BEGIN {printf "%.2f", c / t / 1e6}')
      ratio=$(awk -v a="$vt" -v b="$t" 'BEGIN {printf "%.1fx", a / b}')
    fi
    printf '%-22s %10s %9s %9s %8s | %9s %9s %7s\n' "$fmt-$n" "$cells" "$t" "$rate" "$rss" "$vt" "$vr" "$ratio"
  done
done
echo "cfdtiles: read + OpenFOAM centres + all fields, best of $runs; vtk: vtkOpenFOAMReader internal mesh + cell fields"
echo "(no centres), best of 3; ratio = vtk seconds / cfdtiles seconds (above 1: cfdtiles is faster)."
[ "$have_vtk" = 1 ] || echo "vtk columns empty: python3-vtk9 is not installed (apt-get install python3-vtk9)."
