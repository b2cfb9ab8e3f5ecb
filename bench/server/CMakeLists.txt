# bench/server: cfdtiles-serve against nginx on the same tiles (run.sh prints the figures).
add_executable(bench_server_dataset gen_dataset.cpp)
target_link_libraries(bench_server_dataset PRIVATE cfdtiles_shared cfdtiles_warnings)
