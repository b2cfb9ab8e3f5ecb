# Tests of the LoD builder. The core tests run on cells held in memory; the CLI
# tests drive cfdtiles-preprocess on cases written by cfdtiles-synth.
cfdtiles_add_gtest(build_core_test lod_builder_test.cpp halo_test.cpp bucket_test.cpp glb_writer_test.cpp
                   prefetch_reader_test.cpp)
target_link_libraries(build_core_test PRIVATE cfdtiles_tiler)
target_include_directories(build_core_test PRIVATE ${PROJECT_SOURCE_DIR}/preprocess/tiler/src)

cfdtiles_add_gtest(build_pipeline_test pipeline_test.cpp pipeline_errors_test.cpp golden_test.cpp series_test.cpp
                   predict_test.cpp)
target_link_libraries(build_pipeline_test PRIVATE cfdtiles_tiler)

cfdtiles_add_gtest(build_cli_test cli_test.cpp)
target_link_libraries(build_cli_test PRIVATE cfdtiles_tiler)
add_dependencies(build_cli_test cfdtiles-preprocess cfdtiles-synth)
cfdtiles_add_gtest(build_translation_test translation_cli_test.cpp)
target_link_libraries(build_translation_test PRIVATE cfdtiles_tiler)
add_dependencies(build_translation_test cfdtiles-preprocess cfdtiles-synth)
# A transient result made by Debian's icoFoam in the test (skipped without OpenFOAM),
# built and served; the reference comes from OpenFOAM's own cell centres.
cfdtiles_add_gtest(build_transient_test transient_cli_test.cpp cavity_case.cpp tile_reference.cpp)
target_link_libraries(build_transient_test PRIVATE cfdtiles_tiler cfdtiles_server_testkit)
add_dependencies(build_transient_test cfdtiles-preprocess cfdtiles-serve)
# Collated cases made by Debian's decomposePar in the test (skipped without OpenFOAM).
cfdtiles_add_gtest(build_collated_test collated_cli_test.cpp cavity_case.cpp)
target_link_libraries(build_collated_test PRIVATE cfdtiles_tiler)
add_dependencies(build_collated_test cfdtiles-preprocess)
