# preprocess/foam  : cfdtiles_foam, the streaming OpenFOAM case reader (+ cell centres)
# preprocess/build : cfdtiles_build, binner → LoD builder → encoder → pack writer, GLB writer
# preprocess/cli   : the cfdtiles-preprocess executable, one cmd_<name>.cpp per subcommand
foreach(dir foam build accuracy)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
add_subdirectory(cli)
