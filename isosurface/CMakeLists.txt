# cfdtiles_iso: iso-surfaces of a dataset as binary glTF, for `cfdtiles-preprocess isosurface`
# and the server's /isosurface endpoint (the same bytes from both). One job per file:
# cube_cases (the marching-cubes table), tile_store (decoded tiles held), sample_block (a
# region's samples from it and its neighbours), region_mesher, mesh_merge (seam welding),
# extract (orchestration, bounded memory), request (parameters and their canonical text),
# iso_glb (the GLB layout).
add_library(cfdtiles_iso STATIC
  src/cube_cases.cpp
  src/tile_store.cpp
  src/sample_block.cpp
  src/region_mesher.cpp
  src/mesh_merge.cpp
  src/extract.cpp
  src/request.cpp
  src/iso_glb.cpp)
target_include_directories(cfdtiles_iso PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cfdtiles_iso PUBLIC cfdtiles_shared Threads::Threads PRIVATE cfdtiles_work_team cfdtiles_warnings)
