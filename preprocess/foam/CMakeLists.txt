# cfdtiles_foam: the streaming OpenFOAM case reader (polyMesh, vol fields, cell centres).
add_library(cfdtiles_foam STATIC
  src/scanner.cpp
  src/collated.cpp
  src/dict.cpp
  src/dict_directives.cpp
  src/lists.cpp
  src/mesh_files.cpp
  src/point_store.cpp
  src/centres.cpp
  src/centres_ordered.cpp
  src/shared_faces.cpp
  src/fields.cpp
  src/patch_values.cpp
  src/cell_table.cpp
  src/grad_scheme.cpp
  src/grad_pass.cpp
  src/grad_rows.cpp
  src/grad_io.cpp
  src/grad_table.cpp
  src/grad_window.cpp
  src/derivation.cpp
  src/quantities.cpp
  src/quantity_streams.cpp
  src/derived_taps.cpp
  src/piece.cpp
  src/case.cpp
  src/whole_mesh.cpp
  src/units.cpp)
target_include_directories(cfdtiles_foam PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cfdtiles_foam PUBLIC glm::glm Threads::Threads PRIVATE cfdtiles_fd_io cfdtiles_work_team ZLIB::ZLIB cfdtiles_warnings)
