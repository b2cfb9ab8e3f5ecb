# Sourced by the server benchmarks (bench/server, bench/load); needs $bin set.
# bench_tmp PID_VARS...: makes the scratch folder $tmp and, at exit, kills the processes whose
# ids the named variables then hold (in that order), waits for them and removes $tmp.
bench_tmp() {
  tmp=$(mktemp -d)
  bench_pid_vars=("$@")
  trap bench_cleanup EXIT
}
bench_cleanup() {
  local var
  for var in "${bench_pid_vars[@]}"; do
    [[ -n ${!var:-} ]] && kill "${!var}" 2>/dev/null || true
  done
  wait 2>/dev/null || true
  rm -rf "$tmp"
}
# start_serve ARGS...: (after bench_tmp) runs "$bin/cfdtiles-serve ARGS... --port 0" in the background, output in
# $tmp/serve.out and $tmp/serve.err, and sets serve_pid and serve_url (http://HOST:PORT) once it
# says where it listens; stops the script when it does not start.
start_serve() {
  "$bin/cfdtiles-serve" "$@" --port 0 >"$tmp/serve.out" 2>"$tmp/serve.err" &
  serve_pid=$!
  for _ in $(seq 200); do grep -q '^listening on ' "$tmp/serve.out" && break; sleep 0.05; done
  serve_url=$(sed -n 's|^listening on \(http://[^/]*\)/$|\1|p' "$tmp/serve.out")
  [[ -n $serve_url ]] || { echo "cfdtiles-serve did not start: $(cat "$tmp/serve.err")" >&2; exit 1; }
}
