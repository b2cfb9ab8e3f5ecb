# cfdtiles_foam: the streaming OpenFOAM case reader (polyMesh, vol fields, cell centres).
add_library(cfdtiles_foam STATIC
  src/scanner.cpp
  src/dict.cpp
  src/lists.cpp
  src/mesh_files.cpp
  src/point_store.cpp
  src/centres.cpp
  src/centres_ordered.cpp
  src/fields.cpp
  src/piece.cpp
  src/case.cpp
  src/units.cpp)
target_include_directories(cfdtiles_foam PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(cfdtiles_foam PUBLIC glm::glm Threads::Threads PRIVATE ZLIB::ZLIB cfdtiles_warnings)
