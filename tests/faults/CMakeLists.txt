# Fault injection against the real binaries: kill -9 of the builder, a full disk, damaged
# datasets at server start and after it, clients vanishing mid-response. Uses the server
# tests' process launcher and HTTP client (tests/server, added before this folder).
if(NOT TARGET cfdtiles_server_testkit)
  message(WARNING "tests/faults needs tests/server's cfdtiles_server_testkit; fault tests not built")
  return()
endif()
cfdtiles_add_gtest(faults_tests process.cpp build_faults_test.cpp serve_faults_test.cpp serve_root_test.cpp)
target_link_libraries(faults_tests PRIVATE cfdtiles_server cfdtiles_server_testkit)
add_dependencies(faults_tests cfdtiles-serve cfdtiles-preprocess cfdtiles-synth)
