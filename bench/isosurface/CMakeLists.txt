# iso_bench: iso-surface extraction time, peak decoded tiles and peak RSS, on a dataset of the
# thesis' size (24 x 4 x 35 = 3,360 regions) that it generates, and on any built dataset.
# Not a test: it only prints figures (docs/performance.md "Iso-surfaces").
add_executable(iso_bench iso_bench.cpp)
target_link_libraries(iso_bench PRIVATE cfdtiles_iso cfdtiles_tiler cfdtiles_warnings)
