# cfdtiles-serve and its library (request handling apart from sessions and the listener).
# cfdtiles_server: the pure handler, dataset catalog, tile cache, metrics, static files and
# CLI parsing, with no sockets (unit tests and fuzz targets link it). cfdtiles-serve adds the
# Beast listener and sessions.
add_library(cfdtiles_server STATIC
  src/catalog.cpp
  src/catalog_watch.cpp
  src/config.cpp
  src/handler.cpp
  src/handler_api.cpp
  src/handler_iso.cpp
  src/iso_service.cpp
  src/http_util.cpp
  src/metrics.cpp
  src/static_files.cpp
  src/tile_cache.cpp)
target_include_directories(cfdtiles_server PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cfdtiles_server PUBLIC cfdtiles_shared cfdtiles_cli cfdtiles_iso Boost::headers Threads::Threads
                      PRIVATE cfdtiles_warnings)
# Beast without its separately compiled parts; no deprecated interfaces.
target_compile_definitions(cfdtiles_server PUBLIC BOOST_BEAST_USE_STD_STRING_VIEW BOOST_ASIO_NO_DEPRECATED)

add_executable(cfdtiles-serve
  src/access_log.cpp
  src/listener.cpp
  src/main.cpp
  src/session.cpp)
target_link_libraries(cfdtiles-serve PRIVATE cfdtiles_server cfdtiles_warnings)
