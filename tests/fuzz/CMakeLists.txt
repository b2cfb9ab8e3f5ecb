# libFuzzer targets (configure with clang and -DCFDTILES_FUZZ=ON; scripts/fuzz.sh runs them).
# cmake/sanitizers.cmake instruments everything with fuzzer-no-link + ASan + UBSan; only these
# executables link the libFuzzer driver. Seed corpora: corpus/<target>/.
function(cfdtiles_add_fuzzer name)
  add_executable(${name} ${ARGN})
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE cfdtiles_warnings)
endfunction()

# OpenFOAM header, dictionaries, lists (label/scalar/vector, ascii/binary), faces, boundary.
cfdtiles_add_fuzzer(fuzz_foam fuzz_foam.cpp)
target_include_directories(fuzz_foam PRIVATE ${CMAKE_SOURCE_DIR}/preprocess/foam/src)
target_link_libraries(fuzz_foam PRIVATE cfdtiles_foam)

# manifest.json text -> Manifest (and back, which must parse again).
cfdtiles_add_fuzzer(fuzz_manifest fuzz_manifest.cpp)
target_link_libraries(fuzz_manifest PRIVATE cfdtiles_shared)

# Stored tile frame + fuzzed encoding/shuffle/min/max/raw_size -> decode_tile.
cfdtiles_add_fuzzer(fuzz_tile fuzz_tile.cpp)
target_link_libraries(fuzz_tile PRIVATE cfdtiles_shared)

# Raw HTTP bytes -> beast request_parser -> the pure handler on a real (fixture) dataset.
cfdtiles_add_fuzzer(fuzz_http fuzz_http.cpp ${CMAKE_SOURCE_DIR}/tests/server/dataset_fixture.cpp)
target_include_directories(fuzz_http PRIVATE ${CMAKE_SOURCE_DIR}/tests/server ${CMAKE_SOURCE_DIR}/tests/shared)
target_link_libraries(fuzz_http PRIVATE cfdtiles_server)

# tiles.idx + tiles.pack bytes -> PackReader::open and a read of every entry.
cfdtiles_add_fuzzer(fuzz_pack fuzz_pack.cpp)
target_link_libraries(fuzz_pack PRIVATE cfdtiles_shared)
