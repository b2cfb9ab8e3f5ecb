# cfdtiles-synth: the OpenFOAM case generator (see tools/synth/README.md or --help).

# The analytic field formulas, header-only, for tests and accuracy tools: #include "analytic.hpp".
add_library(cfdtiles_synth_analytic INTERFACE)
target_include_directories(cfdtiles_synth_analytic INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(cfdtiles-synth
  main.cpp
  options.cpp
  grid.cpp
  submesh.cpp
  foam_file.cpp
  mesh_files.cpp
  field_files.cpp
  case_writer.cpp)
target_link_libraries(cfdtiles-synth PRIVATE cfdtiles_warnings cfdtiles_cli cfdtiles_synth_analytic cfdtiles_work_team
                                             ZLIB::ZLIB glm::glm Threads::Threads)
