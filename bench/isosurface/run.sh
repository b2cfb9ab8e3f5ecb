#!/usr/bin/env bash
# Iso-surface benchmark (docs/performance.md "Iso-surfaces"): windAroundBuildings p = -25 at
# LoD 4 (when ../shared/testdata has it) through the CLI, and a generated dataset of the thesis'
# size (3,360 regions, 110 M cells at LoD 5) in process.
#   bench/isosurface/run.sh [BUILD_DIR] [WORK_DIR]
set -euo pipefail
cd "$(dirname "$0")/../.."
build=${1:-build}
work=${2:-/tmp/cfdtiles-bench-iso}
bin=$build/bin
mkdir -p "$work"
tar=../shared/testdata/windAroundBuildings.tar.zst
if [ -f "$tar" ]; then
  [ -d "$work/windAroundBuildings" ] || tar --zstd -xf "$tar" -C "$work"
  [ -d "$work/wind" ] || "$bin/cfdtiles-preprocess" build "$work/windAroundBuildings" "$work/wind" \
    --region-size 50 --max-lod 4 --fields p,U --quiet
  for i in 1 2 3; do
    /usr/bin/time -f "  CLI end to end %e s, peak RSS %M KiB" "$bin/cfdtiles-preprocess" isosurface "$work/wind" \
      --quantity p --value -25 --lod 4 -o "$work/wind-p.glb"
  done
  "$bin/iso_bench" run "$work/wind" --quantity p --value -25 --lod 4 --threads 1 --repeat 3
fi
[ -f "$work/hills5/manifest.json" ] || "$bin/iso_bench" make "$work/hills5" --cells-lod 5 --threads 2
for t in 1 2; do "$bin/iso_bench" run "$work/hills5" --quantity p --value 0 --lod 5 --threads "$t" --repeat 2; done
"$bin/iso_bench" run "$work/hills5" --quantity p --value 0 --lod 5 --threads 2 --repeat 1 --color-by p
