# Sourced by the MPI tests and the MPI bench: how mpirun runs here and in CI (root, containers,
# more ranks than cores). Exits 77 (CTest's skip) when mpirun or the MPI build is missing.
#   mpi_run NP ARGS...   runs cfdtiles-preprocess-mpi ARGS on NP ranks
if ! command -v mpirun >/dev/null 2>&1; then
  echo "SKIP: mpirun not found (Debian: openmpi-bin)"
  exit 77
fi
if [ ! -x "$BIN/cfdtiles-preprocess-mpi" ]; then
  echo "SKIP: $BIN/cfdtiles-preprocess-mpi not built (CMake found no MPI)"
  exit 77
fi
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
export OMPI_MCA_rmaps_base_oversubscribe=1
# Shared memory and loopback only; no single-copy (CMA needs ptrace, often denied in containers).
export OMPI_MCA_btl=self,vader OMPI_MCA_btl_vader_single_copy_mechanism=none
# The point-to-point layer over those (ob1): left to choose, Open MPI first tries UCX and others,
# which costs most of a short job's start.
export OMPI_MCA_pml=${OMPI_MCA_pml:-ob1}
export OMPI_MCA_plm_rsh_agent=
# A rank waiting in a collective yields its core instead of spinning on it: on a machine whose
# cores are shared (CI, or more ranks than cores) the spinning rank would slow the working ones.
export OMPI_MCA_mpi_yield_when_idle=${OMPI_MCA_mpi_yield_when_idle:-1}
# Under the ASan build: Open MPI's own allocations left at exit are not the build's leaks. Its
# components stay loaded (no dlclose) and stacks are unwound fully, so they are named and suppressed.
export OMPI_MCA_mca_base_component_disable_dlclose=1 PMIX_MCA_mca_base_component_disable_dlclose=1
export LSAN_OPTIONS="suppressions=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/lsan.supp:fast_unwind_on_malloc=0${LSAN_OPTIONS:+:$LSAN_OPTIONS}"
mpi_run() {
  local np=$1
  shift
  mpirun --allow-run-as-root --oversubscribe -np "$np" "$BIN/cfdtiles-preprocess-mpi" "$@"
}
