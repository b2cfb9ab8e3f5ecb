# Iso-surface tests. Datasets of analytic fields are built in the test; VTK's
# vtkFlyingEdges3D (Debian python3-vtk9) is the peer for area and bounds; the Khronos glTF
# validator (npm gltf-validator in web/node_modules) checks the files.
add_library(cfdtiles_iso_testkit STATIC iso_testkit.cpp)
target_link_libraries(cfdtiles_iso_testkit PUBLIC cfdtiles_iso cfdtiles_tiler cfdtiles_test_subprocess PRIVATE cfdtiles_warnings)
target_compile_definitions(cfdtiles_iso_testkit PRIVATE
  CFDTILES_BIN_DIR="${CMAKE_BINARY_DIR}/bin" CFDTILES_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_include_directories(cfdtiles_iso_testkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

cfdtiles_add_gtest(iso_test request_test.cpp surface_test.cpp vtk_test.cpp)
target_link_libraries(iso_test PRIVATE cfdtiles_iso_testkit)

cfdtiles_add_gtest(iso_cli_test cli_test.cpp)
target_link_libraries(iso_cli_test PRIVATE cfdtiles_iso_testkit)
add_dependencies(iso_cli_test cfdtiles-preprocess)

cfdtiles_add_gtest(iso_server_test server_test.cpp)
target_link_libraries(iso_server_test PRIVATE cfdtiles_iso_testkit cfdtiles_server_testkit)
add_dependencies(iso_server_test cfdtiles-serve cfdtiles-preprocess)
