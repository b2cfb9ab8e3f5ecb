# cfdtiles-preprocess-mpi against the serial build (byte-identical packs) and its failure
# handling; skipped (exit 77) where mpirun or the MPI build is missing.
if(TARGET cfdtiles-preprocess-mpi)
  add_test(NAME mpi_build COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_build_test.sh ${CMAKE_BINARY_DIR}/bin)
  add_test(NAME mpi_build_wind COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi_wind_test.sh ${CMAKE_BINARY_DIR}/bin
                                       ${CFDTILES_TESTDATA})
  # The ASan build (scripts/test.sh) runs the test several times slower: full stack unwinding
  # (mpi_env.sh) for the leak suppressions.
  set_tests_properties(mpi_build mpi_build_wind PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 900)
endif()
