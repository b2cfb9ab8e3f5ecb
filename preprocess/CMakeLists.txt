# preprocess/foam  : cfdtiles_foam, the streaming OpenFOAM case reader (+ cell centres)
# preprocess/tiler : cfdtiles_tiler, binner → LoD builder → encoder → pack writer, GLB writer
# preprocess/cli   : the cfdtiles-preprocess executable, one cmd_<name>.cpp per subcommand
foreach(dir foam tiler accuracy)
  add_subdirectory(${dir})
endforeach()
add_subdirectory(cli)
