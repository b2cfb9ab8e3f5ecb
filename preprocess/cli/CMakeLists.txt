# Every cmd_<name>.cpp registers one subcommand (see command.hpp); adding a subcommand is
# adding a file.
file(GLOB cmd_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(cfdtiles-preprocess main.cpp args.cpp build_args.cpp build_summary.cpp ${cmd_sources})
target_include_directories(cfdtiles-preprocess PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(cfdtiles-preprocess PRIVATE cfdtiles_warnings cfdtiles_cli cfdtiles_shared cfdtiles_foam cfdtiles_tiler
                      cfdtiles_accuracy cfdtiles_iso Threads::Threads)
