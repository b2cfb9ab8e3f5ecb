#!/usr/bin/env bash
# The README's curl examples, run against a real cfdtiles-serve on a fixture dataset.
# usage: curl_examples.sh PATH/cfdtiles-serve PATH/server_fixture_writer
set -euo pipefail
serve=$1
writer=$2
tmp=$(mktemp -d)
pid=
cleanup() {
  [[ -n $pid ]] && kill "$pid" 2>/dev/null || true
  rm -rf "$tmp"
}
trap cleanup EXIT
fail() { echo "FAIL: $*" >&2; exit 1; }
# has PATTERN: stdin contains PATTERN (reads all of stdin, so curl never gets SIGPIPE under pipefail)
has() { grep -c -e "$1" >/dev/null; }

"$writer" "$tmp/wind" 0 0.01 0.02
"$serve" --data "$tmp/wind" --port 0 >"$tmp/out" 2>"$tmp/err" &
pid=$!
for _ in $(seq 100); do grep -q '^listening on ' "$tmp/out" && break; sleep 0.05; done
base=$(sed -n 's|^listening on \(http://[^/]*\)/$|\1|p' "$tmp/out")
[[ -n $base ]] || fail "server did not start: $(cat "$tmp/err")"
echo "server at $base"

# --- the examples (with localhost:8080 replaced by $base) ---
# List the datasets served
curl -s "$base/api/datasets" | has '"name": "wind"' || fail "dataset list"
# The manifest (revalidate with its ETag: 304 when unchanged)
curl -s "$base/api/datasets/wind" | has '"format": "cfdtiles-dataset"' || fail "manifest"
etag=$(curl -sI "$base/api/datasets/wind" | tr -d '\r' | sed -n 's/^[Ee][Tt]ag: //p')
code=$(curl -s -o /dev/null -w '%{http_code}' -H "If-None-Match: $etag" "$base/api/datasets/wind")
[[ $code == 304 ]] || fail "If-None-Match gave $code"
# A tile as stored (one zstd frame), decompressed with the zstd tool: 6^3 float32 = 864 bytes
if command -v zstd >/dev/null; then
  n=$(curl -s "$base/api/datasets/wind/tiles/0/p/2" | zstd -d | wc -c)
  [[ $n == 864 ]] || fail "zstd -d of a tile gave $n bytes"
fi
# The same tile decoded by the server: little-endian float32, shape in X-Tile-Shape
n=$(curl -s "$base/api/datasets/wind/tiles/0/p/2?format=raw" | wc -c)
[[ $n == 864 ]] || fail "raw tile gave $n bytes"
# Only the headers (shape, dtype, encoding, min/max)
curl -sI "$base/api/datasets/wind/tiles/0/U/2" | has '^X-Tile-Shape: 6,6,6,3' || fail "HEAD X-Tile-Shape"
# A byte range of the geometry (the GLB magic)
[[ $(curl -s -r 0-3 "$base/api/datasets/wind/geometry") == glTF ]] || fail "Range on geometry"
# An iso-surface as binary glTF (the GLB magic)
[[ $(curl -s "$base/api/datasets/wind/isosurface?quantity=p&value=0&lod=2" | head -c 4) == glTF ]] || fail "isosurface"
# Liveness and Prometheus metrics
[[ $(curl -s "$base/healthz") == ok ]] || fail "healthz"
curl -s "$base/metrics" | has '^cfdtiles_requests_total{route="tile",status="200"}' || fail "metrics"
# Errors are JSON
curl -s "$base/api/datasets/wind/tiles/x/p/0" | has '"error":"Bad Request"' || fail "JSON error"
# Times: the names in the manifest, a tile of one time, its ETag and X-Tile-Time, a time not there
curl -s "$base/api/datasets/wind" | python3 -c 'import json,sys; print(json.load(sys.stdin)["times"])' |
  has "\['0', '0.01', '0.02'\]" || fail "manifest times"
if command -v zstd >/dev/null; then
  n=$(curl -s "$base/api/datasets/wind/tiles/0/p/2?time=0.02" | zstd -d | wc -c)
  [[ $n == 864 ]] || fail "zstd -d of a tile of time 0.02 gave $n bytes"
fi
e1=$(curl -sI "$base/api/datasets/wind/tiles/0/p/2?time=0.01" | tr -d '\r' | sed -n 's/^[Ee][Tt]ag: //p')
e2=$(curl -sI "$base/api/datasets/wind/tiles/0/p/2?time=0.02" | tr -d '\r' | sed -n 's/^[Ee][Tt]ag: //p')
[[ -n $e1 && $e1 != "$e2" ]] || fail "ETags of two times: '$e1' '$e2'"
curl -sI "$base/api/datasets/wind/tiles/0/p/2?time=0.02" | has '^X-Tile-Time: 0.02' || fail "X-Tile-Time"
curl -s "$base/api/datasets/wind/tiles/0/p/2?time=9" | has '"times":\["0","0.01","0.02"\]' || fail "404 times"

kill -TERM "$pid"
wait "$pid" || fail "exit status $? after SIGTERM"
pid=
echo "curl examples: all OK"
