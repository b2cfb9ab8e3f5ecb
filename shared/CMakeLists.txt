# cfdtiles_shared: what preprocess and server both need (no Boost.Asio here).
file(GLOB shared_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(cfdtiles_shared STATIC ${shared_sources})
target_include_directories(cfdtiles_shared PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cfdtiles_shared PUBLIC nlohmann_json::nlohmann_json glm::glm PkgConfig::ZSTD Threads::Threads
                      PRIVATE cfdtiles_warnings)
