# cfdtiles_tiler: the out-of-core LoD preprocessor behind `cfdtiles-preprocess build`.
# Stages, one file each: bucket (pass 1: bin cells into partition files; placement_file:
# where each cell went, for the later times of a series), accumulator +
# lod_builder (pass 2: voxel means, parent fallback, flags), halo + part_store (neighbour
# voxels at the same LoD), tile_encoder, dataset_writer (temp dir, pack, manifest, rename),
# glb_writer (wall patches), progress, build_pipeline (orchestration, time by time). The core only sees a
# CellSource; foam_source adapts the OpenFOAM reader to it (time_plan: which times and
# fields), so the core is testable with cells held in memory.
set(build_core_sources
  src/scratch_file.cpp
  src/cell_source.cpp
  src/placement_file.cpp
  src/bucket.cpp
  src/bin_pass.cpp
  src/region_pass.cpp
  src/lod_builder.cpp
  src/halo.cpp
  src/part_store.cpp
  src/tile_encoder.cpp
  src/dataset_writer.cpp
  src/glb_writer.cpp
  src/progress.cpp
  src/cancel.cpp
  src/memory_plan.cpp
  src/series_stats.cpp
  src/append_base.cpp
  src/build_pipeline.cpp
  src/tile_text.cpp
  src/foam_source.cpp
  src/time_plan.cpp)
add_library(cfdtiles_tiler STATIC ${build_core_sources})
target_include_directories(cfdtiles_tiler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cfdtiles_tiler PUBLIC cfdtiles_shared cfdtiles_foam Threads::Threads PRIVATE cfdtiles_work_team cfdtiles_warnings)
