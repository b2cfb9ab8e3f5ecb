# cfdtiles_shared: what preprocess and server both need (no Boost.Asio here).
file(GLOB shared_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cfdtiles_shared STATIC ${shared_sources})
target_include_directories(cfdtiles_shared PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cfdtiles_shared PUBLIC cfdtiles_fd_io nlohmann_json::nlohmann_json glm::glm PkgConfig::ZSTD Threads::Threads
                      PRIVATE cfdtiles_warnings)

# cfdtiles_cli: how every command reads its command line (CLI11, one configuration) and the
# byte-size parser they share. Apart from cfdtiles_shared so that cfdtiles-synth links only it.
add_library(cfdtiles_cli STATIC cli/cli_app.cpp cli/byte_size.cpp)
target_include_directories(cfdtiles_cli PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cfdtiles_cli PUBLIC CLI11::CLI11 PRIVATE cfdtiles_warnings)

# cfdtiles_fd_io: whole-buffer reads and writes with EINTR retried, for every component that
# does file I/O on descriptors (the OpenFOAM reader links it without the rest of shared/).
add_library(cfdtiles_fd_io STATIC io/fd_io.cpp)
target_include_directories(cfdtiles_fd_io PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cfdtiles_fd_io PRIVATE cfdtiles_warnings)

# cfdtiles_work_team: the thread team of every parallel loop (the reader links it without the
# rest of shared/).
add_library(cfdtiles_work_team STATIC parallel/work_team.cpp)
target_include_directories(cfdtiles_work_team PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cfdtiles_work_team PUBLIC Threads::Threads PRIVATE cfdtiles_warnings)
