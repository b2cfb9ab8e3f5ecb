# Tile codec throughput: encode/decode MB/s and compression ratio per encoding, shuffle and
# zstd level; XXH64 GB/s. Prints a table; not a test.
add_executable(cfdtiles-bench-codec codec_bench.cpp)
target_link_libraries(cfdtiles-bench-codec PRIVATE cfdtiles_shared cfdtiles_warnings)
