#pragma once
// Command line of cfdtiles-serve (CLI11, as every command: cfdtiles/cli_app.hpp); errors name
// the option.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "cfdtiles/server/catalog.hpp"

namespace cfdtiles::server {

struct Config {
  std::vector<DatasetSpec> datasets;
  std::vector<std::string> data_roots;  // --data-root: folders of datasets, watched
  std::string bind = "127.0.0.1";
  uint16_t port = 8080;
  int threads = 0;                      // 0: one per hardware thread
  uint64_t cache_bytes = 256ull << 20;  // tile cache budget
  std::string web;                      // static web root; empty: none
  std::string access_log;               // "" none, "-" stdout, else a file
  size_t max_connections = 1024;
  double timeout_s = 10;           // header read (incl. keep-alive idle) and write progress
  size_t max_header_bytes = 8192;  // request line + headers; over it: 431 (414 for the line)
  double shutdown_grace_s = 10;    // SIGTERM: in-flight responses get this long
  // Iso-surfaces (/api/datasets/{ds}/isosurface): extraction threads apart from the I/O
  // threads, requests waiting for one (more get 503), the triangle limit (an estimate or a
  // surface over it gets 422) and the budget of the cache of finished files.
  int iso_workers = 2;
  size_t iso_queue = 16;
  uint64_t iso_max_triangles = 10'000'000;
  uint64_t iso_cache_bytes = 256ull << 20;
  bool help = false;
};

// nullopt with `error` set on bad arguments; help set (and nothing else checked) for --help.
std::optional<Config> parse_args(const std::vector<std::string>& args, std::string& error);
std::string usage();  // the generated --help text

}  // namespace cfdtiles::server
