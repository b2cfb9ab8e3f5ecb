#!/usr/bin/env bash
# The README's main command: set up, generate the built-in sample case (a small city block with
# buildings, analytic wind and pressure), inspect it, preprocess it into LoD tiles, serve it and
# print the URL to open.
#   scripts/demo.sh [--port 8080] [--bind 127.0.0.1] [--check]
#   --check: serve on a free port, fetch the dataset list, the manifest, a tile, the geometry and
#   the client page once, then stop (scripts/test.sh runs it).
set -euo pipefail
cd "$(dirname "$0")/.."
port=8080
bind=127.0.0.1
check=0
while [ $# -gt 0 ]; do
  case "$1" in
    --port) port=$2; shift ;;
    --bind) bind=$2; shift ;;
    --check) check=1 ;;
    *) echo "usage: scripts/demo.sh [--port N] [--bind ADDR] [--check]" >&2; exit 2 ;;
  esac
  shift
done

build_dir=${CFDTILES_BUILD_DIR:-build}
bash scripts/setup.sh --build-dir "$build_dir"
bin=$build_dir/bin
sample=sample
mkdir -p "$sample"

echo "== 1/4 generating the sample case in $sample/city (binary OpenFOAM, buildings as wall patches)"
rm -rf "$sample/city"
"$bin/cfdtiles-synth" "$sample/city" --cells 96,64,32 --size 960,640,160 --buildings 12 \
  --refine-box 300,200,0,660,440,60 --format binary --seed 7

echo "== 2/4 inspecting it"
"$bin/cfdtiles-preprocess" inspect "$sample/city"

echo "== 3/4 preprocessing into LoD tiles ($sample/city-tiles)"
"$bin/cfdtiles-preprocess" build "$sample/city" "$sample/city-tiles" --region-size 80 --max-lod 4 --force

echo "== 4/4 serving"
if [ "$check" = 1 ]; then
  log=$(mktemp)
  "$bin/cfdtiles-serve" --data "city=$sample/city-tiles" --web web --bind 127.0.0.1 --port 0 > "$log" 2>&1 &
  pid=$!
  trap 'kill $pid 2>/dev/null || true; rm -f "$log"' EXIT
  for _ in $(seq 50); do grep -q "listening on" "$log" && break; sleep 0.1; done
  url=$(grep -o 'http://[^ ]*' "$log" | head -1)
  curl -fsS "${url}api/datasets" > /dev/null
  manifest=$(curl -fsS "${url}api/datasets/city")
  region=$(printf '%s' "$manifest" | grep -o '"id": *[0-9]*' | head -1 | grep -o '[0-9]*$')
  tile_bytes=$(curl -fsS "${url}api/datasets/city/tiles/$region/p/2?format=raw" | wc -c)
  # LoD 2 with a one-voxel halo: 6^3 float32 values.
  [ "$tile_bytes" = $((6 * 6 * 6 * 4)) ] || { echo "demo check: tile $region/p/2 has $tile_bytes bytes" >&2; exit 1; }
  [ "$(curl -fsS -r 0-3 "${url}api/datasets/city/geometry")" = glTF ]
  page=$(curl -fsS "${url}")
  case "$page" in *"<html"*|*"<HTML"*) ;; *) echo "demo check: no web client at $url" >&2; exit 1 ;; esac
  echo "demo check ok: $url"
  exit 0
fi
echo
echo "  open  http://$bind:$port/  in a browser (Ctrl-C stops the server)"
echo
exec "$bin/cfdtiles-serve" --data "city=$sample/city-tiles" --web web --bind "$bind" --port "$port"
