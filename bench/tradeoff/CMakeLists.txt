# cfdtiles-tradeoff: the speed/accuracy trade table (run.sh drives it; see docs/tradeoff.md).
add_executable(cfdtiles-tradeoff tradeoff_table.cpp)
target_link_libraries(cfdtiles-tradeoff PRIVATE cfdtiles_shared cfdtiles_warnings)
