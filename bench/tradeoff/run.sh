#!/usr/bin/env bash
# The speed/accuracy trade table (docs/tradeoff.md): builds a case once per encoding
# (f32, f16, q16, q8), measures every LoD against every cell with `cfdtiles-preprocess
# accuracy`, times the web client's decode in a browser Worker with bench/web/decode-bench.mjs (when
# node, Chromium, web/node_modules and cfdtiles-serve are there), then times the C++ decode of every
# tile with cfdtiles-tradeoff and prints the table (with the worker columns when they were measured).
#
# usage: bench/tradeoff/run.sh [BUILD_DIR] [WORK_DIR]
#   BUILD_DIR  where bin/cfdtiles-{synth,preprocess,tradeoff,serve} are (default: build)
#   WORK_DIR   scratch (default: /tmp/cfdtiles-tradeoff); results: WORK_DIR/<case>/{accuracy.*,table.md}
# Cases: a generated analytic one (cfdtiles-synth, 400k cells, m = 100 m, LoD 0..5) and, when
# ../shared/testdata exists, windAroundBuildings (m = 50 m, LoD 0..5).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build=$(cd "${1:-$root/build}" && pwd)
work=${2:-/tmp/cfdtiles-tradeoff}
bin=$build/bin
testdata=${CFDTILES_TESTDATA:-$root/../shared/testdata}
mkdir -p "$work"
chromium=${CFDTILES_CHROMIUM:-/usr/bin/chromium}

# The browser-worker bench needs node, Chromium, playwright-core in web/node_modules and cfdtiles-serve.
worker_bench_missing() {
  command -v node > /dev/null || { echo "node not found"; return; }
  [[ -x $chromium ]] || { echo "no Chromium at $chromium"; return; }
  [[ -d $root/web/node_modules/playwright-core ]] || { echo "web/node_modules missing (npm ci in web/)"; return; }
  [[ -x $bin/cfdtiles-serve ]] || { echo "no $bin/cfdtiles-serve"; return; }
}

# measure NAME CASE_DIR REGION_SIZE MAX_LOD
measure() {
  local name=$1 case_dir=$2 m=$3 lod=$4 out=$work/$1
  mkdir -p "$out"
  local datasets=()
  for enc in f32 f16 q16 q8; do
    echo "== $name: build --encoding $enc (m=$m, LoD 0..$lod)" >&2
    /usr/bin/time -f "   %e s, peak RSS %M kB" \
      "$bin/cfdtiles-preprocess" build "$case_dir" "$out/ds-$enc" --region-size "$m" --max-lod "$lod" \
      --encoding "$enc" --fields p,U --force --quiet > "$out/build-$enc.log" 2>&1 || { cat "$out/build-$enc.log" >&2; exit 1; }
    tail -n 1 "$out/build-$enc.log" >&2
    datasets+=("$out/ds-$enc")
  done
  echo "== $name: accuracy" >&2
  /usr/bin/time -f "   %e s, peak RSS %M kB" \
    "$bin/cfdtiles-preprocess" accuracy "$case_dir" "${datasets[@]}" --json "$out/accuracy.json" \
    --markdown "$out/accuracy.md" --svg "$out/accuracy.svg"
  local worker_args=() why
  why=$(worker_bench_missing)
  if [[ -z $why ]]; then
    echo "== $name: browser-worker decode" >&2
    (cd "$root/web" && node ../bench/web/decode-bench.mjs --bin "$bin" --json "$out/worker-decode.json" \
      "${datasets[@]}") > "$out/worker-decode.md"
    worker_args=(--worker-json "$out/worker-decode.json")
  else
    echo "(browser-worker decode skipped: $why)" >&2
  fi
  echo "== $name: trade table" >&2
  "$bin/cfdtiles-tradeoff" "$out/accuracy.json" "${worker_args[@]}" | tee "$out/table.md"
  echo
}

synth_case=$work/analytic-case
"$bin/cfdtiles-synth" "$synth_case" -q --force --cells 100,80,50 --size 1000,800,500 --format binary
measure analytic "$synth_case" 100 5

if [[ -f $testdata/windAroundBuildings.tar.zst ]]; then
  rm -rf "$work/wab-src" && mkdir -p "$work/wab-src"
  tar --zstd -xf "$testdata/windAroundBuildings.tar.zst" -C "$work/wab-src"
  wab=$(dirname "$(dirname "$(find "$work/wab-src" -type d -name polyMesh | head -n 1)")")
  measure windAroundBuildings "$wab" 50 5
else
  echo "(no $testdata/windAroundBuildings.tar.zst: windAroundBuildings skipped)" >&2
fi
