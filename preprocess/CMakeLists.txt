# preprocess/foam  : cfdtiles_foam, the streaming OpenFOAM case reader (+ cell centres)
# preprocess/tiler : cfdtiles_tiler, binner → LoD builder → encoder → pack writer, GLB writer
# preprocess/cli   : the cfdtiles-preprocess executable, one cmd_<name>.cpp per subcommand
# preprocess/mpi   : cfdtiles-preprocess-mpi, the build over MPI ranks (only where MPI is found)
foreach(dir foam tiler accuracy)
  add_subdirectory(${dir})
endforeach()
add_subdirectory(cli)
add_subdirectory(mpi)
