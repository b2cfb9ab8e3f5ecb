#!/usr/bin/env bash
# cfdtiles-serve under load; prints the figures (not a test).
#   bench/load/run.sh [BUILD_DIR]   (needs cfdtiles-serve, bench_server_dataset, bench_load_slowloris)
# 1. wrk DURATION s (default 60) at CONNECTIONS (256) over a random tile mix: errors, req/s,
#    p99, and the server's peak VmRSS (sampled every 0.2 s) against --cache CACHE (4M, below the 6 MiB dataset, so it evicts).
# 2. IDLE (1000) slowloris connections for SLOW_SECONDS (30) while a normal client measures p99.
# 3. SIGTERM while wrk runs: the server must exit 0 within its grace period.
# env: DURATION, CONNECTIONS, CACHE, IDLE, SLOW_SECONDS, THREADS (server threads, 2), REGIONS (8)
set -euo pipefail
build=${1:-build}
bin=$(cd "$build/bin" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=../serve_lib.sh
source "$here/../serve_lib.sh"
duration=${DURATION:-60}
conns=${CONNECTIONS:-256}
cache=${CACHE:-4M}
idle=${IDLE:-1000}
slow_seconds=${SLOW_SECONDS:-30}
threads=${THREADS:-2}
regions=${REGIONS:-8}
command -v wrk >/dev/null || { echo "run.sh: wrk not found" >&2; exit 1; }
ulimit -n 65536 2>/dev/null || ulimit -n "$(ulimit -Hn)"
[ "$(ulimit -n)" -ge $((idle + 64)) ] || { echo "run.sh: ulimit -n $(ulimit -n) is too low for $idle sockets" >&2; exit 1; }

pid=
bench_tmp pid

"$bin/bench_server_dataset" "$tmp/data" "$regions" >/dev/null
export URLS="$tmp/data/urls.txt"
data_mib=$(du -sm "$tmp/data/bench" | cut -f1)

start() {  # start the server; sets pid and url
  start_serve --data "$tmp/data/bench" --threads "$threads" --cache "$cache" --max-connections $((idle + 512)) "$@"
  pid=$serve_pid
  url=$serve_url
}
rss_kib() { awk '/^VmRSS:/ {print $2; f = 1} END {if (!f) print 0}' "/proc/$1/status" 2>/dev/null || echo 0; }
wrk_errors() {  # non-2xx/3xx + socket errors from wrk's output
  local non2xx sock
  non2xx=$(sed -n 's/^ *Non-2xx or 3xx responses: *//p' <<<"$1")
  sock=$(sed -n 's/^ *Socket errors: connect \([0-9]*\), read \([0-9]*\), write \([0-9]*\), timeout \([0-9]*\)/\1+\2+\3+\4/p' <<<"$1")
  echo $(( ${non2xx:-0} + ${sock:-0} ))
}
fail=0
echo "dataset: $(wc -l <"$URLS") tiles, $data_mib MiB; cfdtiles-serve --threads $threads --cache $cache; $(nproc) CPUs"

# 1. wrk + RSS.
start
rss0=$(rss_kib "$pid")
peak=$rss0
wrk -t2 -c"$conns" -d"${duration}s" --latency -s "$here/../server/random_tiles.lua" "$url" >"$tmp/wrk.out" &
wrk_pid=$!
while kill -0 "$wrk_pid" 2>/dev/null; do
  r=$(rss_kib "$pid"); [ "$r" -gt "$peak" ] && peak=$r; sleep 0.2
done
wait "$wrk_pid"
out=$(cat "$tmp/wrk.out")
errs=$(wrk_errors "$out")
cache_kib=$(( $(numfmt --from=iec "${cache%B}") / 1024 ))
echo "wrk ${duration}s x $conns connections: $(sed -n 's/^Requests\/sec: *//p' <<<"$out") req/s," \
  "p99 $(awk '/^ *99%/ {print $2}' <<<"$out"), errors $errs"
echo "RSS: start $((rss0 / 1024)) MiB, peak $((peak / 1024)) MiB, cache budget $((cache_kib / 1024)) MiB" \
  "(peak - start = $(((peak - rss0) / 1024)) MiB)"
[ "$errs" -eq 0 ] || { echo "FAIL: wrk saw errors"; sed -n '/Socket errors\|Non-2xx/p' <<<"$out"; fail=1; }
# Budget + 32 MiB for the connections' buffers and allocator slack.
[ $((peak - rss0)) -le $((cache_kib + 32768)) ] || { echo "FAIL: RSS grew past the cache budget"; fail=1; }

# 2. slowloris while a normal client measures latency (same server, warm cache).
"$bin/bench_load_slowloris" "${url##*:}" "$idle" "$slow_seconds" "$URLS" || { echo "FAIL: slowloris goal"; fail=1; }
kill -TERM "$pid"; wait "$pid" || true; pid=

# 3. SIGTERM during wrk.
start --shutdown-grace 5
wrk -t2 -c"$conns" -d10s -s "$here/../server/random_tiles.lua" "$url" >"$tmp/wrk2.out" 2>&1 &
wrk_pid=$!
sleep 3
t0=$(date +%s.%N)
kill -TERM "$pid"
rc=0; wait "$pid" || rc=$?
echo "SIGTERM under load (wrk -c$conns): exit $rc after $(awk "BEGIN {printf \"%.2f\", $(date +%s.%N) - $t0}") s" \
  "$(grep -ciE 'sanitizer|terminate|abort' "$tmp/serve.err" || true) error lines on stderr"
pid=
wait "$wrk_pid" || true
[ "$rc" -eq 0 ] || { echo "FAIL: unclean shutdown"; tail -5 "$tmp/serve.err"; fail=1; }
exit $fail
