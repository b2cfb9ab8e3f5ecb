#!/usr/bin/env bash
# cfdtiles-serve under load while its dataset is republished: wrk on the random tile mix of
# run.sh against a --data-root dataset, once undisturbed and once while the dataset is replaced
# (written beside, two renames, as `build --force` does) every REPUBLISH_S seconds. Prints req/s,
# p99 and the non-2xx / socket errors of both (goal: 0 errors while republishing).
# usage: bench/server/republish.sh [BUILD_DIR]
# env: DURATION (s, default 10), CONNECTIONS (64), THREADS (server threads, 2), REGIONS (8),
#      REPUBLISH_S (0.5)
set -euo pipefail
build=${1:-build}
bin=$(cd "$build/bin" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=../serve_lib.sh
source "$here/../serve_lib.sh"
duration=${DURATION:-10}
conns=${CONNECTIONS:-64}
threads=${THREADS:-2}
regions=${REGIONS:-8}
every=${REPUBLISH_S:-0.5}
command -v wrk >/dev/null || { echo "republish.sh: wrk not found" >&2; exit 1; }

serve_pid=
pub_pid=
bench_tmp pub_pid serve_pid

"$bin/bench_server_dataset" "$tmp/data" "$regions"
export URLS="$tmp/data/urls.txt"
mkdir -p "$tmp/root"
cp -r "$tmp/data/bench" "$tmp/root/bench"
start_serve --data-root "$tmp/root" --threads "$threads" --cache 1G
url=$serve_url

republish() {
  local n=0
  while true; do
    sleep "$every"
    cp -r "$tmp/data/bench" "$tmp/root/bench.tmp-$n"
    mv "$tmp/root/bench" "$tmp/root/bench.old.tmp-$n"
    mv "$tmp/root/bench.tmp-$n" "$tmp/root/bench"
    rm -rf "$tmp/root/bench.old.tmp-$n"
    n=$((n + 1))
    echo "$n" >"$tmp/republished"
  done
}

run_wrk() {  # label
  local out rps p99 errs
  out=$(wrk -t2 -c"$conns" -d"${duration}s" --latency -s "$here/random_tiles.lua" "$url")
  rps=$(awk '/^Requests\/sec:/ { print $2 }' <<<"$out")
  p99=$(awk '$1 == "99%" { print $2 }' <<<"$out")
  errs=$(awk '/Non-2xx/ { n += $NF } /Socket errors/ { print } END { printf "non-2xx %d", n }' <<<"$out")
  printf '%-22s %12.0f %10s   %s\n' "$1" "$rps" "$p99" "$errs"
}

echo "tiles: $(wc -l <"$URLS"), wrk -t2 -c$conns -d${duration}s, cfdtiles-serve --threads $threads," \
  "$(nproc) CPUs, load $(cut -d' ' -f1 /proc/loadavg)"
printf '%-22s %12s %10s   %s\n' run req/s p99 errors
wrk -t2 -c"$conns" -d2s -s "$here/random_tiles.lua" "$url" >/dev/null  # warm-up
run_wrk undisturbed
republish &
pub_pid=$!
run_wrk "republish every ${every}s"
kill "$pub_pid" 2>/dev/null || true
wait "$pub_pid" 2>/dev/null || true
pub_pid=
echo "republished $(cat "$tmp/republished" 2>/dev/null || echo 0) times during the run;" \
  "server log lines: $(grep -c 'serving dataset' "$tmp/serve.err")"
