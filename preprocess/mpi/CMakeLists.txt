# cfdtiles-preprocess-mpi: the distributed `build` (MPI ranks share the read, the LoD passes and
# the pack; output identical to cfdtiles-preprocess build). Only built where MPI is found
# (Debian: libopenmpi-dev, with openmpi-bin for mpirun). The C API is used from C++.
enable_language(C)
find_package(MPI COMPONENTS C)
if(NOT MPI_C_FOUND)
  message(STATUS "MPI not found: cfdtiles-preprocess-mpi is not built (install libopenmpi-dev)")
  return()
endif()
message(STATUS "MPI ${MPI_C_VERSION} found: building cfdtiles-preprocess-mpi")
set(cli_dir ${CMAKE_CURRENT_SOURCE_DIR}/../cli)
add_executable(cfdtiles-preprocess-mpi main.cpp comm.cpp exchange.cpp rank_share.cpp shared_pack.cpp
               distributed_time.cpp distributed_build.cpp
               ${cli_dir}/args.cpp ${cli_dir}/build_args.cpp ${cli_dir}/build_summary.cpp)
target_include_directories(cfdtiles-preprocess-mpi PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${cli_dir})
target_link_libraries(cfdtiles-preprocess-mpi PRIVATE cfdtiles_warnings cfdtiles_cli cfdtiles_shared cfdtiles_foam
                      cfdtiles_tiler MPI::MPI_C Threads::Threads)
# mpi.h from C++ would pull in the (deprecated) C++ bindings, which MPI::MPI_C does not link.
target_compile_definitions(cfdtiles-preprocess-mpi PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
