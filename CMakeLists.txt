cmake_minimum_required(VERSION 3.25)
project(cfdtiles VERSION 0.1.0 LANGUAGES CXX)

# Out-of-core visualisation of massive CFD results in a web browser (see README.md).
# Components, one folder each: shared/ (grid maths, tile key, manifest, codecs, pack),
# isosurface/ (marching cubes to binary glTF, used by the CLI and the server),
# preprocess/ (OpenFOAM reader, LoD builder, CLI), tools/synth (case generator),
# server/ (Boost.Beast tile server), web/ (WebGL2 client), tests/, bench/.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CFDTILES_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CFDTILES_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(CFDTILES_FUZZ "Build libFuzzer targets (needs clang)" OFF)
option(CFDTILES_BUILD_BENCH "Build the benchmarks under bench/" ON)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

include(cmake/warnings.cmake)
include(cmake/sanitizers.cmake)

find_package(Threads REQUIRED)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(glm REQUIRED)
find_package(Boost 1.74 REQUIRED)
find_package(CLI11 2 REQUIRED)  # Debian: libcli11-dev

add_subdirectory(shared)
add_subdirectory(isosurface)
add_subdirectory(preprocess)
add_subdirectory(tools/synth)
add_subdirectory(server)

if(CFDTILES_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

if(CFDTILES_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()

if(CFDTILES_BUILD_BENCH)
  add_subdirectory(bench)
endif()
