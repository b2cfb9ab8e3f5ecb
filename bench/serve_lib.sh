# Sourced by the server benchmarks (bench/server, bench/load); needs $bin and $tmp set.
# start_serve ARGS...: runs "$bin/cfdtiles-serve ARGS... --port 0" in the background, output in
# $tmp/serve.out and $tmp/serve.err, and sets serve_pid and serve_url (http://HOST:PORT) once it
# says where it listens; stops the script when it does not start.
start_serve() {
  "$bin/cfdtiles-serve" "$@" --port 0 >"$tmp/serve.out" 2>"$tmp/serve.err" &
  serve_pid=$!
  for _ in $(seq 200); do grep -q '^listening on ' "$tmp/serve.out" && break; sleep 0.05; done
  serve_url=$(sed -n 's|^listening on \(http://[^/]*\)/$|\1|p' "$tmp/serve.out")
  [[ -n $serve_url ]] || { echo "cfdtiles-serve did not start: $(cat "$tmp/serve.err")" >&2; exit 1; }
}
