# Tests of cfdtiles_shared (grid maths, codecs, hash, pack, manifest), of the work team and of `plan`.
cfdtiles_add_gtest(shared_grid_test grid_test.cpp grid_translation_test.cpp)
target_link_libraries(shared_grid_test PRIVATE cfdtiles_shared)

cfdtiles_add_gtest(shared_hash_test hash_test.cpp)
target_link_libraries(shared_hash_test PRIVATE cfdtiles_shared)

cfdtiles_add_gtest(shared_codec_test codec_test.cpp)
target_link_libraries(shared_codec_test PRIVATE cfdtiles_shared)

cfdtiles_add_gtest(shared_pack_test pack_test.cpp)
target_link_libraries(shared_pack_test PRIVATE cfdtiles_shared)

cfdtiles_add_gtest(shared_manifest_test manifest_test.cpp)
target_link_libraries(shared_manifest_test PRIVATE cfdtiles_shared)

# Runs the built cfdtiles-preprocess (skips itself when the binary is absent).
cfdtiles_add_gtest(shared_plan_cli_test plan_cli_test.cpp)
target_link_libraries(shared_plan_cli_test PRIVATE nlohmann_json::nlohmann_json)
add_dependencies(shared_plan_cli_test cfdtiles-preprocess)

cfdtiles_add_gtest(shared_cli_app_test cli_app_test.cpp)
target_link_libraries(shared_cli_app_test PRIVATE cfdtiles_cli cfdtiles_fd_io)

cfdtiles_add_gtest(shared_work_team_test work_team_test.cpp)
target_link_libraries(shared_work_team_test PRIVATE cfdtiles_work_team)
