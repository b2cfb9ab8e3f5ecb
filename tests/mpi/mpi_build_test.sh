#!/usr/bin/env bash
# cfdtiles-preprocess-mpi against cfdtiles-preprocess build on generated cases:
#   - a 50k-cell case decomposed into 4: np 1, 2, 4 (oversubscribed), 1 and 2 threads per rank;
#   - derived quantities (Q, vorticity) on 4 pieces: np 1, 2, 4, each rank preparing only its
#     pieces and those across their processor patches;
#   - a reconstructed case (one piece, read by the last rank) on 3 ranks;
#   - three times, no halo, 3 pieces on 2 ranks (p and U, then with Q); --append of the two
#     later times to a dataset of the first, and with nothing new;
#   - a collated case (processors4/ from Debian's decomposePar, when installed) on 3 ranks;
#   - the bucket files linked between the ranks' scratch (the default on one machine) and sent
#     through MPI (--exchange mpi), with --memory-budget 16M so that it takes several rounds;
# tiles.pack, tiles.idx and geometry.glb byte-identical, manifest.json equal but for "build".
# Then failures: a rank that throws (clean error from every rank), a rank that fails inside the
# exchange (as links: a clean error; through MPI: MPI_Abort), a rank killed by SIGKILL: non-zero exit, no dataset at OUT; a rerun
# succeeds, identical, and leaves no temporary directory.
#   mpi_build_test.sh BIN_DIR
set -euo pipefail
BIN=$(cd "$1" && pwd)
. "$(dirname "$0")/mpi_env.sh"
W=$(mktemp -d)
trap 'rm -rf "$W"' EXIT
cd "$W"
fail() { echo "FAIL: $*"; exit 1; }
same() {  # same REFERENCE DATASET
  for f in tiles.pack tiles.idx geometry.glb; do
    [ -f "$1/$f" ] || continue
    cmp -s "$1/$f" "$2/$f" || fail "$2/$f differs from the serial $1/$f"
  done
  /usr/bin/python3 - "$1/manifest.json" "$2/manifest.json" <<'PY' || fail "$2/manifest.json differs from the serial one"
import json, sys
a, b = (json.load(open(p)) for p in sys.argv[1:3])
for m in (a, b):
    m.pop("build")
sys.exit(0 if a == b else 1)
PY
  echo "ok: $2 identical to $1"
}
build_opts=(--region-size 20 --max-lod 3 --quiet)

"$BIN/cfdtiles-synth" case4 --target-cells 50000 --decompose 4 -q >/dev/null
"$BIN/cfdtiles-preprocess" build case4 serial "${build_opts[@]}" --threads 2 >/dev/null
for run in "1 2" "2 1" "2 2" "4 1"; do
  set -- $run
  mpi_run "$1" build case4 "np$1-t$2" "${build_opts[@]}" --threads "$2" >"np$1-t$2.log" 2>&1 ||
    { cat "np$1-t$2.log"; fail "np $1, threads $2"; }
  same serial "np$1-t$2"
done
grep -q "ranks     4" np4-t1.log || fail "the summary lists no ranks"
# On one machine every rank sees the others' scratch: the bucket files were linked, not sent;
# --exchange mpi sends them through MPI, to the same dataset.
exchange_of() { /usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["build"]["bucket_exchange"])' "$1/manifest.json"; }
[ "$(exchange_of np4-t1)" = links ] || fail "np4-t1: buckets exchanged by $(exchange_of np4-t1), expected links"
mpi_run 4 build case4 np4-mpi "${build_opts[@]}" --threads 1 --exchange mpi >/dev/null 2>&1 || fail "np 4, --exchange mpi"
same serial np4-mpi
[ "$(exchange_of np4-mpi)" = mpi ] || fail "np4-mpi: buckets exchanged by $(exchange_of np4-mpi), expected mpi"

# Derived quantities (gradients across the processor patches) on 1, 2 and 4 ranks: each rank
# passes over the meshes of its own pieces and of those across their processor patches only
# (4 slabs: piece i borders i - 1 and i + 1), which the build record's ranks say.
"$BIN/cfdtiles-synth" derived --target-cells 30000 --decompose 4 -q >/dev/null
derived_opts=(--region-size 20 --max-lod 3 --fields p,U,Q,vorticity --quiet)
"$BIN/cfdtiles-preprocess" build derived derived-serial "${derived_opts[@]}" --threads 2 >/dev/null
for run in "1 4" "2 3,3" "4 2,3,3,2"; do
  set -- $run
  mpi_run "$1" build derived "derived-np$1" "${derived_opts[@]}" --threads 1 >"derived-np$1.log" 2>&1 ||
    { cat "derived-np$1.log"; fail "derived quantities on $1 ranks"; }
  same derived-serial "derived-np$1"
  /usr/bin/python3 - "derived-np$1/manifest.json" "$2" <<'PY2' || fail "derived quantities on $1 ranks: not the pieces expected"
import json, sys
m = json.load(open(sys.argv[1]))
ranks, cells = m["build"]["ranks"], m["source"]["cells"]
passed = [r["derive_pieces"] for r in ranks]
expected = [int(n) for n in sys.argv[2].split(",")]
print("  derive_pieces per rank %s (expected %s), derive_cells %s of %d" %
      (passed, expected, [r["derive_cells"] for r in ranks], cells))
ok = passed == expected and all(0 < r["derive_cells"] <= cells for r in ranks)
ok = ok and all(r["derive_cells"] < cells for r in ranks if r["derive_pieces"] < 4)
sys.exit(0 if ok else 1)
PY2
done

"$BIN/cfdtiles-synth" whole --target-cells 20000 -q >/dev/null
"$BIN/cfdtiles-preprocess" build whole whole-serial "${build_opts[@]}" >/dev/null
mpi_run 3 build whole whole-np3 "${build_opts[@]}" >/dev/null 2>&1 || fail "reconstructed case on 3 ranks"
same whole-serial whole-np3

"$BIN/cfdtiles-synth" series --target-cells 20000 --decompose 3 --times 3 -q >/dev/null
series_opts=(--region-size 20 --max-lod 3 --times all --halo 0 --quiet)
"$BIN/cfdtiles-preprocess" build series series-serial "${series_opts[@]}" >/dev/null
mpi_run 2 build series series-np2 "${series_opts[@]}" >/dev/null 2>&1 || fail "series on 2 ranks"
same series-serial series-np2
# The same with Q: the halo's values are read again at each time, the centres kept from the first.
"$BIN/cfdtiles-preprocess" build series series-q-serial "${series_opts[@]}" --fields p,U,Q >/dev/null
mpi_run 2 build series series-q-np2 "${series_opts[@]}" --fields p,U,Q >/dev/null 2>&1 || fail "series with Q on 2 ranks"
same series-q-serial series-q-np2
# --append: the first time built by the serial build, the two later ones added on 2 ranks, as
# the serial build's --append adds them (halo 1, the default: the extended dataset's regions
# and their parts); then, with nothing new, "up to date" and the dataset left as it is.
first=$(ls series/processor0 | grep -v constant | sort -g | head -1)
"$BIN/cfdtiles-preprocess" build series series-base --region-size 20 --max-lod 3 --times "$first" --quiet >/dev/null
cp -a series-base series-append-serial
cp -a series-base series-append-np2
"$BIN/cfdtiles-preprocess" build series series-append-serial --append --quiet >/dev/null
mpi_run 2 build series series-append-np2 --append --quiet >append.log 2>&1 || { cat append.log; fail "--append on 2 ranks"; }
same series-append-serial series-append-np2
/usr/bin/python3 -c 'import json,sys; m = json.load(open(sys.argv[1])); sys.exit(0 if len(m["times"]) == 3 else 1)' \
  series-append-np2/manifest.json || fail "--append on 2 ranks: the dataset does not hold 3 times"
cp series-append-np2/tiles.pack appended.pack
mpi_run 2 build series series-append-np2 --append >append-again.log 2>&1 || { cat append-again.log; fail "--append with nothing new on 2 ranks"; }
grep -q "is up to date" append-again.log || { cat append-again.log; fail "--append with nothing new: no 'up to date'"; }
cmp -s appended.pack series-append-np2/tiles.pack || fail "--append with nothing new changed the dataset"

# A collated case (processors4/, written by Debian's decomposePar; skipped without OpenFOAM).
export WM_PROJECT_DIR=${WM_PROJECT_DIR:-/usr/share/openfoam} FOAM_ETC=${FOAM_ETC:-/usr/share/openfoam/etc}
if command -v decomposePar >/dev/null 2>&1; then
  "$BIN/cfdtiles-synth" collated --target-cells 20000 -q >/dev/null
  cat >collated/system/decomposeParDict <<'DICT'
FoamFile { version 2.0; format ascii; class dictionary; object decomposeParDict; }
numberOfSubdomains 4;
method hierarchical;
hierarchicalCoeffs { n (2 2 1); delta 0.001; order xyz; }
DICT
  (cd collated && decomposePar -fileHandler collated >../decompose.log 2>&1) || { cat decompose.log; fail "decomposePar"; }
  [ -d collated/processors4 ] || fail "decomposePar wrote no processors4/"
  "$BIN/cfdtiles-preprocess" build collated collated-serial "${build_opts[@]}" >/dev/null
  mpi_run 3 build collated collated-np3 "${build_opts[@]}" >/dev/null 2>&1 || fail "collated case on 3 ranks"
  same collated-serial collated-np3
else
  echo "skip: no decomposePar (Debian's openfoam), collated case not tested"
fi

# The bucket exchange through MPI in several rounds: --memory-budget 16M gives rounds of 2 MiB per peer.
"$BIN/cfdtiles-synth" rounds --target-cells 200000 --decompose 2 -q >/dev/null
"$BIN/cfdtiles-preprocess" build rounds rounds-serial --region-size 20 --max-lod 3 --memory-budget 16M --quiet >/dev/null
mpi_run 2 build rounds rounds-np2 --region-size 20 --max-lod 3 --memory-budget 16M --exchange mpi --quiet >/dev/null 2>&1 ||
  fail "16M budget on 2 ranks"
same rounds-serial rounds-np2
rounds=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["build"]["ranks"][0]["exchange_rounds"])' \
  rounds-np2/manifest.json)
[ "$rounds" -gt 1 ] || fail "the 16M build exchanged in $rounds round(s), expected several"
echo "ok: exchange in $rounds rounds"

# A usage error is reported once, with exit code 2.
set +e
mpi_run 2 build case4 bad --region-size 10 --max-lod 3 --halo 2 --quiet >bad.log 2>&1
rc=$?
set -e
[ "$rc" -ne 0 ] || fail "--halo 2 was accepted"
[ "$(grep -c -- 'option --halo' bad.log)" = 1 ] || { cat bad.log; fail "the option error is not reported once"; }
[ ! -e bad ] || fail "a dataset was left by a refused build"

no_dataset() {  # no_dataset OUT LOG: nothing at OUT; the temporary directory at most (a killed job's)
  [ ! -e "$1" ] || fail "$1 exists after a failed build"
  for t in "$1".tmp-*; do
    [ -e "$t" ] || continue
    [ -f "$t/manifest.json" ] && fail "$t holds a manifest after a failed build"
  done
  echo "ok: $1 not published ($(head -c 200 "$2" | tr '\n' ' '))"
}
# 2:exchange twice: in the links (a local error, told to every rank) and in MPI_Alltoallv (MPI_Abort).
for fault in 1:lod 2:exchange 2:exchange:mpi 3:write:kill 0:publish; do
  extra=()
  [ "${fault%:mpi}" = "$fault" ] || { fault=${fault%:mpi}; extra=(--exchange mpi); }
  set +e
  CFDTILES_MPI_FAULT=$fault mpi_run 4 build case4 faulty "${build_opts[@]}" "${extra[@]}" >fault.log 2>&1
  rc=$?
  set -e
  [ "$rc" -ne 0 ] || { cat fault.log; fail "fault $fault: exit code 0"; }
  case $fault in
    *:kill) ;;
    *) grep -q "fault injected at phase" fault.log || { cat fault.log; fail "fault $fault: no message"; } ;;
  esac
  no_dataset faulty fault.log
done
# A killed job's processes may still be exiting when mpirun returns; the rerun removes their
# temporary directories once they are gone.
for t in faulty.tmp-*; do
  [ -e "$t" ] || continue
  pid=${t##*.tmp-}
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.2; done
done
mpi_run 4 build case4 faulty "${build_opts[@]}" >/dev/null 2>&1 || fail "the rerun after the faults failed"
same serial faulty
ls -d faulty.tmp-* 2>/dev/null && fail "temporary directories left after the rerun"
echo "mpi_build_test: all ok"
