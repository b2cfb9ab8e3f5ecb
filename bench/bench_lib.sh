# shellcheck shell=bash
# Sourced by the benchmark scripts that build or read cases (bench/read, bench/tiler).
# need_bins BUILD_DIR NAME...: stops the script (exit 2) unless BUILD_DIR/bin/NAME is built.
need_bins() {
  local build=$1 b
  shift
  for b in "$@"; do
    [ -x "$build/bin/$b" ] || { echo "missing $build/bin/$b: cmake --build $build --target $b" >&2; exit 2; }
  done
}
# find_vtk_python: sets py to Debian's own python3 (python3-vtk9 installs there; a pyenv or venv
# python3 on PATH lacks it) and have_vtk to 1 when it imports vtk (the peer reader), else 0.
find_vtk_python() {
  py=/usr/bin/python3
  [ -x "$py" ] || py=python3
  have_vtk=0
  "$py" -c "import vtk" 2>/dev/null && have_vtk=1
  return 0
}
