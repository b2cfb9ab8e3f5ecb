# cfdtiles-serve: unit tests of the pure handler (no sockets) and integration tests that run
# the real binary on an ephemeral loopback port.
add_library(cfdtiles_server_testkit STATIC dataset_fixture.cpp http_client.cpp server_process.cpp)
target_include_directories(cfdtiles_server_testkit PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_SOURCE_DIR}/tests/shared)
target_link_libraries(cfdtiles_server_testkit PUBLIC cfdtiles_shared cfdtiles_test_subprocess PRIVATE cfdtiles_warnings)
target_compile_definitions(cfdtiles_server_testkit PRIVATE CFDTILES_BIN_DIR="${CMAKE_BINARY_DIR}/bin")

cfdtiles_add_gtest(server_unit_tests http_util_test.cpp handler_test.cpp catalog_test.cpp cache_config_test.cpp)
target_link_libraries(server_unit_tests PRIVATE cfdtiles_server cfdtiles_server_testkit)

cfdtiles_add_gtest(server_http_tests http_api_test.cpp http_e2e_test.cpp http_hardening_test.cpp
                   http_lifecycle_test.cpp)
target_link_libraries(server_http_tests PRIVATE cfdtiles_server_testkit)
add_dependencies(server_http_tests cfdtiles-serve)

# Writes the fixture dataset into a directory (for the curl examples).
add_executable(server_fixture_writer fixture_writer_main.cpp)
target_link_libraries(server_fixture_writer PRIVATE cfdtiles_server_testkit cfdtiles_warnings)

find_program(CURL_PROGRAM curl)
if(CURL_PROGRAM)
  add_test(NAME server_curl_examples
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/curl_examples.sh $<TARGET_FILE:cfdtiles-serve>
                   $<TARGET_FILE:server_fixture_writer>)
  set_tests_properties(server_curl_examples PROPERTIES TIMEOUT 60)
endif()
