#!/usr/bin/env bash
# The MPI build against the serial build on the same cores: a cfdtiles-synth case decomposed
# into 4 pieces (PIECES), built by `cfdtiles-preprocess build --threads 2` (the peer) and by
# `mpirun -np 2 cfdtiles-preprocess-mpi build --threads 1`, RUNS rounds of the two in turn.
# Prints each round, the best of each and their ratio, and the median of the rounds' ratios
# (goal: MPI / serial <= 1.15; the median is the figure to quote on a machine whose speed drifts
# between rounds, as this one's does), checks that the packs
# are byte-identical, then the per-phase figures of np 1, 2 and 4 from the manifests' build
# records (read, bin, exchange and its bytes, halo exchange, LoD, write, pack copy; the
# slowest rank's seconds) for docs/scale-out.md.
#   bench/mpi/scale.sh [BUILD_DIR] [WORK_DIR]      defaults: build /tmp/cfdtiles-bench-mpi
# Environment: CELLS (default 8000000: 7.68 M cells; at 2000000 mpirun's start, a fixed 0.3 s here, is a
# quarter of the serial build), PIECES (the decomposition, 4), RUNS (default 5), REGION (25), LOD (5), NPS ("1 2 4"),
# FIELDS (--fields; default the case's p and U; e.g. p,U,Q: then also the derive seconds, the
# slowest rank's, and the pieces each rank passed over to prepare them).
# Wall times include mpirun's start and MPI_Init/MPI_Finalize (0.25-0.3 s here), which a small case
# cannot hide.
set -euo pipefail
build=${1:-build}
work=${2:-/tmp/cfdtiles-bench-mpi}
cells=${CELLS:-8000000}
runs=${RUNS:-5}
region=${REGION:-25}
lod=${LOD:-5}
nps=${NPS:-1 2 4}
BIN=$(cd "$build/bin" && pwd)
. "$(cd "$(dirname "$0")" && pwd)/../../tests/mpi/mpi_env.sh"
mkdir -p "$work"
cd "$work"
pieces=${PIECES:-4}
case_dir=case-$cells
[ "$pieces" = 4 ] || case_dir=case-$cells-p$pieces
[ -d "$case_dir" ] || "$BIN/cfdtiles-synth" "$case_dir" --target-cells "$cells" --decompose "$pieces" --buildings 12 -q
opts=(--region-size "$region" --max-lod "$lod" --quiet --force)
[ -z "${FIELDS:-}" ] || opts+=(--fields "$FIELDS")
calc() { awk "BEGIN { print $1 }"; }
# timed FILE CMD...: runs CMD; FILE gets "wall user sys" (seconds; user and sys of every process
# it started, mpirun's ranks included).
timed() {
  local out=$1
  shift
  local TIMEFORMAT='%R %U %S'
  { time "$@" >/dev/null 2>&1; } 2>"$out"
}
echo "load average before: $(cut -d' ' -f1-3 /proc/loadavg) on $(nproc) cores"
best_serial=999999 best_mpi=999999 cpu_serial=0 cpu_mpi=0 ratios=()
for i in $(seq "$runs"); do
  timed serial.time "$BIN/cfdtiles-preprocess" build "$case_dir" serial "${opts[@]}" --threads 2
  timed mpi.time mpi_run 2 build "$case_dir" np2 "${opts[@]}" --threads 1
  read -r s su ss <serial.time
  read -r m mu ms <mpi.time
  if [ "$(calc "$s < $best_serial")" = 1 ]; then best_serial=$s cpu_serial=$(calc "$su + $ss"); fi
  if [ "$(calc "$m < $best_mpi")" = 1 ]; then best_mpi=$m cpu_mpi=$(calc "$mu + $ms"); fi
  ratios+=("$(calc "$m / $s")")
  printf "run %d: serial (2 threads) %.2f s (CPU %.2f s)   mpirun -np 2 (1 thread each) %.2f s (CPU %.2f s)\n" \
    "$i" "$s" "$(calc "$su + $ss")" "$m" "$(calc "$mu + $ms")"
done
cmp -s serial/tiles.pack np2/tiles.pack && cmp -s serial/tiles.idx np2/tiles.idx || { echo "FAIL: packs differ"; exit 1; }
printf "%s cells, m = %s, LoD 0-%s: serial %.2f s, np 2 %.2f s, ratio %.3f (goal <= 1.15); CPU of those runs %.2f s, %.2f s, ratio %.3f\n" \
  "$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["source"]["cells"])' serial/manifest.json)" "$region" "$lod" \
  "$best_serial" "$best_mpi" "$(calc "$best_mpi / $best_serial")" "$cpu_serial" "$cpu_mpi" "$(calc "$cpu_mpi / $cpu_serial")"
printf "median of the %d rounds' ratios (np 2 / serial): %.3f (goal <= 1.15)\n" "$runs" \
  "$(printf '%s\n' "${ratios[@]}" | sort -g | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }')"

derive_s() { /usr/bin/python3 -c 'import json,sys; print("%.2f" % json.load(open(sys.argv[1]))["build"]["seconds"]["derive"])' "$1"; }
[ -z "${FIELDS:-}" ] || echo "derive (last run): serial $(derive_s serial/manifest.json) s, np 2 $(derive_s np2/manifest.json) s"
echo "load average after: $(cut -d' ' -f1-3 /proc/loadavg)"
for np in $nps; do
  timed np.time mpi_run "$np" build "$case_dir" "np$np" "${opts[@]}" --threads 1
  read -r w u sy <np.time
  printf "np %s (1 thread each): wall %.2f s, CPU %.2f s\n" "$np" "$w" "$(calc "$u + $sy")"
  /usr/bin/python3 - "np$np/manifest.json" <<'PY'
import json, sys
b = json.load(open(sys.argv[1]))["build"]
ranks = b["ranks"]
mx = lambda k: max(r["seconds"][k] for r in ranks)
tot = lambda k: sum(r["bytes"][k] for r in ranks)
print("  slowest rank s: read %.2f bin %.2f exchange %.2f halo-exchange %.2f lod %.2f write %.2f pack-copy %.2f total %.2f"
      % tuple(mx(k) for k in ("read", "bin", "exchange", "halo_exchange", "lod", "write", "pack_copy", "total")))
linked = b.get("bucket_exchange") == "links"
print("  bytes handed over, all ranks: buckets %.1f MiB (%s), halo parts %.1f MiB (%s); pack %.1f MiB; peak RSS per rank max %.0f MiB"
      % (tot("exchange_sent") / 2**20, "as hard links" if linked else "through MPI",
         tot("halo_sent") / 2**20, "copied from the peers' scratch" if linked else "through MPI", tot("pack") / 2**20,
         max(r["peak_rss_bytes"] for r in ranks) / 2**20))
print("  per rank: " + "; ".join("%d: %d pieces, %d cells, %d regions" % (i, r["pieces"], r["cells_read"], r["regions_built"])
                                 for i, r in enumerate(ranks)))
if b["seconds"]["derive"] > 0:
    print("  derive: %.2f s (slowest rank); pieces passed over per rank: %s"
          % (b["seconds"]["derive"], [r.get("derive_pieces", "?") for r in ranks]))
PY
done
