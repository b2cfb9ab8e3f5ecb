# Each component's tests live in their own folder with their own CMakeLists.txt.
# CFDTILES_TESTDATA points at ../shared/testdata (real OpenFOAM cases); tests that need it
# skip themselves when it is absent, the rest of the suite runs without it.
set(CFDTILES_TESTDATA "${CMAKE_SOURCE_DIR}/../shared/testdata" CACHE PATH "Folder with the real OpenFOAM test cases (.tar.zst)")
include(GoogleTest)

function(cfdtiles_add_gtest name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main Threads::Threads cfdtiles_test_subprocess cfdtiles_warnings)
  target_compile_definitions(${name} PRIVATE
    CFDTILES_TESTDATA="${CFDTILES_TESTDATA}"
    CFDTILES_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
    CFDTILES_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

add_subdirectory(support)
foreach(dir shared foam synth tiler mpi derive server accuracy faults isosurface)
  add_subdirectory(${dir})
endforeach()
