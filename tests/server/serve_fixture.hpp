#pragma once
// One fixture dataset, one web root and one running cfdtiles-serve shared by the tests of a
// suite (starting the server per test would cost more than the tests).
#include <gtest/gtest.h>

#include <fstream>
#include <memory>

#include "dataset_fixture.hpp"
#include "http_client.hpp"
#include "server_process.hpp"
#include "temp_dir.hpp"

namespace cfdtiles::test {

class ServedDataset : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new TempDir("server-http");
    data_ = new FixtureDataset(write_fixture_dataset(tmp_->path() / "ds"));
    const auto web = tmp_->path() / "web";
    std::filesystem::create_directories(web);
    std::ofstream(web / "index.html") << "<!doctype html><title>cfdtiles viewer</title>\n";
    std::ofstream(web / "main.js") << "console.log('cfdtiles');\n";
    std::ofstream(tmp_->path() / "secret.txt") << "TOP-SECRET\n";
    std::filesystem::create_symlink(tmp_->path() / "secret.txt", web / "escape.txt");
    server_ = new ServerProcess(
        {"--data", (tmp_->path() / "ds").string(), "--web", web.string(), "--threads", "2", "--timeout", "2"});
  }
  static void TearDownTestSuite() {
    delete server_;
    delete data_;
    delete tmp_;
  }
  static uint16_t port() { return server_->port(); }
  static std::string tile_url(uint32_t region, const std::string& q, int lod) {
    return "/api/datasets/ds/tiles/" + std::to_string(region) + "/" + q + "/" + std::to_string(lod);
  }

  static inline TempDir* tmp_ = nullptr;
  static inline FixtureDataset* data_ = nullptr;
  static inline ServerProcess* server_ = nullptr;
};

}  // namespace cfdtiles::test
