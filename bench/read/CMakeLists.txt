# Reads a case (all pieces): cell centres + every field of the chosen time; prints cells/s, peak RSS.
add_executable(cfdtiles-bench-read read_bench.cpp)
target_link_libraries(cfdtiles-bench-read PRIVATE cfdtiles_foam cfdtiles_warnings)
