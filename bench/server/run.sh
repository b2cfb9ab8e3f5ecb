#!/usr/bin/env bash
# cfdtiles-serve vs nginx on the same tile bytes, same random URL mix, same run.
# usage: bench/server/run.sh [BUILD_DIR]     (needs bench_server_dataset and cfdtiles-serve built)
# env: DURATION (s, default 10), CONNECTIONS (64), THREADS (server threads = nginx workers, 2),
#      WRK_THREADS (2), REGIONS (regions per axis, 8 -> 8x8x4 regions x 2 quantities x 5 LoDs = 2560 tiles),
#      ROUNDS (3: each server measured this many times, alternating which goes first; medians compared)
# Prints req/s, p50 and p99 latency for both and the ratios (goal: req/s >= 1.0x nginx, p99 <= 1.5x).
set -euo pipefail
build=${1:-build}
bin=$(cd "$build/bin" && pwd)
here=$(cd "$(dirname "$0")" && pwd)
# shellcheck source=../serve_lib.sh
source "$here/../serve_lib.sh"
duration=${DURATION:-10}
conns=${CONNECTIONS:-64}
threads=${THREADS:-2}
wrk_threads=${WRK_THREADS:-2}
regions=${REGIONS:-8}
rounds=${ROUNDS:-3}
for tool in wrk nginx curl python3; do
  command -v $tool >/dev/null || { echo "run.sh: $tool not found" >&2; exit 1; }
done

serve_pid=
nginx_pid=
bench_tmp serve_pid nginx_pid

"$bin/bench_server_dataset" "$tmp/data" "$regions"
export URLS="$tmp/data/urls.txt"
tiles=$(wc -l <"$URLS")

start_serve --data "$tmp/data/bench" --threads "$threads" --cache 1G

nginx_port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
mkdir -p "$tmp/nginx/logs"
# nginx at its best for static files: sendfile, open_file_cache, no access log, long keep-alive.
# Started by root, nginx would run its workers as "nobody", who cannot read our mktemp dir.
user_line=
[[ $(id -u) == 0 ]] && user_line="user $(id -un) $(id -gn);"
cat >"$tmp/nginx/nginx.conf" <<CONF
$user_line
worker_processes $threads;
pid $tmp/nginx/nginx.pid;
error_log $tmp/nginx/logs/error.log warn;
events { worker_connections 4096; }
http {
  access_log off;
  sendfile on;
  tcp_nopush on;
  tcp_nodelay on;
  keepalive_requests 1000000;
  keepalive_timeout 65;
  open_file_cache max=20000 inactive=60s;
  open_file_cache_valid 60s;
  default_type application/octet-stream;
  client_body_temp_path $tmp/nginx/body;
  proxy_temp_path $tmp/nginx/proxy;
  fastcgi_temp_path $tmp/nginx/fastcgi;
  uwsgi_temp_path $tmp/nginx/uwsgi;
  scgi_temp_path $tmp/nginx/scgi;
  server {
    listen 127.0.0.1:$nginx_port;
    root $tmp/data/static;
    location / {
      add_header Cache-Control "public, max-age=31536000, immutable";
      add_header Access-Control-Allow-Origin "*";
    }
  }
}
CONF
nginx -p "$tmp/nginx" -e "$tmp/nginx/logs/error.log" -c "$tmp/nginx/nginx.conf" -g 'daemon off;' &
nginx_pid=$!
nginx_url="http://127.0.0.1:$nginx_port"
for _ in $(seq 100); do curl -s -o /dev/null "$nginx_url/" 2>/dev/null && break; sleep 0.05; done

# Same bytes from both before measuring anything.
sample=$(sed -n '100p' "$URLS")
cmp <(curl -s "$serve_url$sample") <(curl -s "$nginx_url$sample") || { echo "bodies differ for $sample" >&2; exit 1; }

# wrk latency "1.23ms" / "456.00us" / "1.02s" -> milliseconds
to_ms() { awk -v v="$1" 'BEGIN { n = v + 0; if (v ~ /us$/) n /= 1000; else if (v ~ /ms$/) n += 0; else if (v ~ /s$/) n *= 1000; printf "%.3f", n }'; }
measure() {  # name url -> "rps p50 p99"
  wrk -t"$wrk_threads" -c"$conns" -d2s -s "$here/random_tiles.lua" "$2" >/dev/null  # warm-up
  local out
  out=$(wrk -t"$wrk_threads" -c"$conns" -d"${duration}s" --latency -s "$here/random_tiles.lua" "$2")
  local rps p50 p99 errors
  rps=$(awk '/^Requests\/sec:/ { print $2 }' <<<"$out")
  p50=$(to_ms "$(awk '$1 == "50%" { print $2 }' <<<"$out")")
  p99=$(to_ms "$(awk '$1 == "99%" { print $2 }' <<<"$out")")
  errors=$(awk '/Non-2xx|Socket errors/ { print }' <<<"$out")
  [[ -z $errors ]] || echo "$1: $errors" >&2
  echo "$rps $p50 $p99"
}

echo "tiles: $tiles, wrk -t$wrk_threads -c$conns -d${duration}s x $rounds rounds (order alternates)," \
  "cfdtiles-serve --threads $threads, nginx worker_processes $threads, $(nproc) CPUs, load $(cut -d' ' -f1 /proc/loadavg)"
printf '%-6s %-16s %12s %10s %10s\n' round server req/s p50_ms p99_ms
: >"$tmp/serve.txt"
: >"$tmp/nginx.txt"
for ((r = 1; r <= rounds; r++)); do
  if ((r % 2)); then order="serve nginx"; else order="nginx serve"; fi
  for who in $order; do
    if [[ $who == serve ]]; then url=$serve_url name=cfdtiles-serve; else url=$nginx_url name=nginx; fi
    read -r rps p50 p99 < <(measure "$name" "$url")
    echo "$rps $p50 $p99" >>"$tmp/$who.txt"
    printf '%-6s %-16s %12.0f %10.3f %10.3f\n' "$r" "$name" "$rps" "$p50" "$p99"
  done
done
# Median over the rounds, per column (the machine may be shared: one bad round should not decide).
median() { sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
col() { awk -v c="$2" '{ print $c }' "$tmp/$1.txt" | median; }
s_rps=$(col serve 1) s_p50=$(col serve 2) s_p99=$(col serve 3)
n_rps=$(col nginx 1) n_p50=$(col nginx 2) n_p99=$(col nginx 3)
printf '%-6s %-16s %12.0f %10.3f %10.3f\n' median cfdtiles-serve "$s_rps" "$s_p50" "$s_p99"
printf '%-6s %-16s %12.0f %10.3f %10.3f\n' median nginx "$n_rps" "$n_p50" "$n_p99"
awk -v a="$s_rps" -v b="$n_rps" -v c="$s_p50" -v d="$n_p50" -v e="$s_p99" -v f="$n_p99" 'BEGIN {
  printf "ratio serve/nginx (medians): req/s %.2fx (goal >= 1.0), p50 %.2fx, p99 %.2fx (goal <= 1.5)\n", a / b, c / d, e / f }'
