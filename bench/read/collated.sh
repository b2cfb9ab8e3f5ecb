#!/usr/bin/env bash
# Collated against uncollated reading: one cfdtiles-synth case (binary, or ascii with FORMAT),
# decomposed by Debian's decomposePar (method hierarchical, 2 x 2 x 1) into processor0..3/ and,
# in a copy, into processors4/ with -fileHandler collated; each read by cfdtiles-bench-read
# (OpenFOAM cell centres + every field, every piece), best of RUNS, alternating the two. The
# ratio is collated seconds / uncollated seconds: the cost of reading blocks by offset.
#   bench/read/collated.sh [BUILD_DIR] [WORK_DIR] [CELLS]   defaults: build /tmp/cfdtiles-bench-collated 1000000
# Environment: RUNS (default 7), THREADS (default: all cores), FORMAT (binary).
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/cfdtiles-bench-collated}
cells=${3:-1000000}
runs=${RUNS:-7}
threads=${THREADS:-0}
format=${FORMAT:-binary}
bin="$build/bin"
# shellcheck source=../bench_lib.sh
source "$(dirname "$0")/../bench_lib.sh"
need_bins "$build" cfdtiles-synth cfdtiles-bench-read
[ -x /usr/bin/decomposePar ] || { echo "decomposePar is not installed (Debian's openfoam)" >&2; exit 2; }
export WM_PROJECT_DIR=/usr/share/openfoam FOAM_ETC=/usr/share/openfoam/etc
base="$work/$format-$cells"
if [ ! -d "$base/uncollated/processor3" ] || [ ! -d "$base/collated/processors4" ]; then
  rm -rf "$base"
  mkdir -p "$base"
  "$bin/cfdtiles-synth" "$base/uncollated" --target-cells "$cells" --buildings 6 --refine-box auto --format "$format" -q
  cat >"$base/uncollated/system/decomposeParDict" <<'EOF'
FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }
numberOfSubdomains 4;
method hierarchical;
coeffs { n (2 2 1); order xyz; }
EOF
  cp -r "$base/uncollated" "$base/collated"
  decomposePar -case "$base/uncollated" -fileHandler uncollated >"$base/uncollated.log" 2>&1
  decomposePar -case "$base/collated" -fileHandler collated >"$base/collated.log" 2>&1
fi
seconds() { "$bin/cfdtiles-bench-read" "$1" --threads "$threads" | awk '/^total/ {print $2}'; }
u=() c=()
for _ in $(seq "$runs"); do
  u+=("$(seconds "$base/uncollated")")
  c+=("$(seconds "$base/collated")")
done
best_u=$(printf '%s\n' "${u[@]}" | sort -n | head -1)
best_c=$(printf '%s\n' "${c[@]}" | sort -n | head -1)
n=$("$bin/cfdtiles-bench-read" "$base/collated" --threads "$threads" | awk '/^cells/ {print $2}')
printf '%-12s %10s %14s %14s %8s\n' format cells "uncollated s" "collated s" ratio
printf '%-12s %10s %14s %14s %8s\n' "$format" "$n" "$best_u" "$best_c" \
  "$(awk -v a="$best_c" -v b="$best_u" 'BEGIN {printf "%.3f", a / b}')"
echo "best of $runs alternating runs each; both read the 4 pieces of the same decomposition."
