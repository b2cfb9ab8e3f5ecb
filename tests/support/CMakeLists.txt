# cfdtiles_test_subprocess: how every test starts a process (subprocess.hpp).
add_library(cfdtiles_test_subprocess STATIC subprocess.cpp)
target_include_directories(cfdtiles_test_subprocess PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(cfdtiles_test_subprocess PRIVATE CFDTILES_BIN_DIR="${CMAKE_BINARY_DIR}/bin")
target_link_libraries(cfdtiles_test_subprocess PUBLIC Threads::Threads PRIVATE cfdtiles_warnings)
