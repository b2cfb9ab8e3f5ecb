# cfdtiles_accuracy: compares every cell of a case with every LoD of datasets built from it
# (error statistics, tile LRU, samplers, JSON/Markdown/SVG report). Used by
# `cfdtiles-preprocess accuracy` and bench/tradeoff.
add_library(cfdtiles_accuracy STATIC
  src/error_stats.cpp
  src/tile_cache.cpp
  src/sampler.cpp
  src/evaluate.cpp
  src/point_sampler.cpp
  src/svg_plot.cpp
  src/report.cpp)
target_include_directories(cfdtiles_accuracy PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cfdtiles_accuracy PUBLIC cfdtiles_foam cfdtiles_shared PRIVATE cfdtiles_warnings)
