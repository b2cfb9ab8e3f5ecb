# bench_build: cfdtiles-synth cases (1 M and 8 M cells, binary and ASCII twins, and the real
# windAroundBuildings when present) through `cfdtiles-preprocess build --max-lod 5`; prints
# cells/s per phase, output/input bytes and peak RSS. Not a test: it only prints figures.
add_executable(bench_build bench_build.cpp)
target_link_libraries(bench_build PRIVATE nlohmann_json::nlohmann_json cfdtiles_cli cfdtiles_warnings)
target_compile_definitions(bench_build PRIVATE CFDTILES_BIN_DIR="${CMAKE_BINARY_DIR}/bin"
                                               CFDTILES_TESTDATA="${CFDTILES_TESTDATA}")
add_dependencies(bench_build cfdtiles-preprocess cfdtiles-synth)

# bench_times: N times of a generated case in one build (--times all) against N single-time
# builds; prints the cost of each extra time relative to one build and the peak RSS.
add_executable(bench_times bench_times.cpp)
target_link_libraries(bench_times PRIVATE nlohmann_json::nlohmann_json cfdtiles_cli cfdtiles_warnings)
target_compile_definitions(bench_times PRIVATE CFDTILES_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(bench_times cfdtiles-preprocess cfdtiles-synth)

# bench_derived: a generated case built with --fields p,U against p,U,Q,vorticity; prints what
# the derived quantities add as a fraction of the p,U build.
add_executable(bench_derived bench_derived.cpp)
target_link_libraries(bench_derived PRIVATE cfdtiles_cli cfdtiles_warnings)
target_compile_definitions(bench_derived PRIVATE CFDTILES_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
add_dependencies(bench_derived cfdtiles-preprocess cfdtiles-synth)
