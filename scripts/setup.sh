#!/usr/bin/env bash
# Install what cfdtiles needs on Debian 12 (only what is missing), then configure and build.
# Used by the README's commands, by .ci/run and by docker/Dockerfile, so the three never drift.
#   scripts/setup.sh [--deps-only] [--test-deps] [--build-dir DIR] [extra cmake args...]
set -euo pipefail
cd "$(dirname "$0")/.."

deps_only=0
test_deps=0
build_dir=build
cmake_args=()
while [ $# -gt 0 ]; do
  case "$1" in
    --deps-only) deps_only=1 ;;
    --test-deps) test_deps=1 ;;
    --build-dir) build_dir=$2; shift ;;
    *) cmake_args+=("$1") ;;
  esac
  shift
done

# Build and run-time packages (Debian 12 names). libopenmpi-dev + openmpi-bin (mpirun): the MPI build,
# cfdtiles-preprocess-mpi (CMake skips it where MPI is missing).
pkgs=(build-essential cmake pkg-config git ca-certificates
      libboost1.81-dev libcli11-dev nlohmann-json3-dev libzstd-dev libglm-dev libgtest-dev zlib1g-dev zstd
      libopenmpi-dev openmpi-bin)
# Node.js + npm fetch the web client's few npm packages (pinned by web/package-lock.json). They may
# come from elsewhere (nodesource's nodejs conflicts with Debian's npm): add Debian's packages only
# when the commands are missing.
command -v node >/dev/null || pkgs+=(nodejs)
command -v npm >/dev/null || pkgs+=(npm)
# What the test suite also drives: a real browser, nginx and curl on loopback, clang for fuzzers.
if [ "$test_deps" = 1 ]; then
  # openfoam: its checkMesh validates the generated cases (tests skip that check without it).
  # python3-numpy, -zstandard, -pytest: the Python client (python/) and its tests.
  # python3-vtk9: VTK's vtkFlyingEdges3D, the peer of the iso-surface tests.
  pkgs+=(chromium curl nginx-light wrk clang libclang-rt-14-dev python3 procps openfoam
         python3-numpy python3-zstandard python3-pytest python3-vtk9)
fi

missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ "${#missing[@]}" -gt 0 ]; then
  echo "setup: installing ${missing[*]}"
  sudo_cmd=""
  [ "$(id -u)" -ne 0 ] && sudo_cmd=sudo
  export DEBIAN_FRONTEND=noninteractive
  $sudo_cmd apt-get update -q
  $sudo_cmd apt-get install -y -q --no-install-recommends "${missing[@]}"
fi

if [ -f web/package-lock.json ] && { [ ! -d web/node_modules ] || [ web/package-lock.json -nt web/node_modules ]; }; then
  # Browser-side packages come from the npm registry, pinned by the committed lockfile.
  (cd web && npm ci --no-audit --no-fund --loglevel=error)
fi

[ "$deps_only" = 1 ] && exit 0

cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release "${cmake_args[@]}"
cmake --build "$build_dir" -j "$(nproc)"
