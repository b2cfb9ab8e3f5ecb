// cfdtiles-serve against damaged datasets written by the real builder: listed as unavailable
// (503 naming the file) while the healthy ones are served, or (damage after start) 500 for the
// damaged tile while the others are served; clients that vanish mid-response do not disturb
// the others.
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "cfdtiles/pack.hpp"
#include "http_client.hpp"
#include "process.hpp"
#include "server_process.hpp"
#include "temp_dir.hpp"

namespace {

using namespace cfdtiles;
using namespace cfdtiles::faults;
namespace fs = std::filesystem;

// One dataset for the whole suite (building it is the slow part).
class ServeFaults : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir("faults-serve");
    const fs::path c = dir_->path() / "case";
    ASSERT_EQ(run({bin("cfdtiles-synth").string(), c.string(), "--cells", "32,24,16", "--buildings", "3", "-q"},
                  dir_->path() / "synth"),
              0);
    ASSERT_EQ(run(build_argv(c, dir_->path() / "ds", {"--zstd-level", "1"}, 4), dir_->path() / "build"), 0)
        << read_text(dir_->path() / "build.err");
  }
  static void TearDownTestSuite() { delete dir_; }
  // A fresh copy to damage.
  fs::path copy(const std::string& name) const {
    const fs::path d = dir_->path() / name;
    fs::remove_all(d);
    fs::copy(dir_->path() / "ds", d);
    return d;
  }
  static test::TempDir* dir_;
};
test::TempDir* ServeFaults::dir_ = nullptr;

void truncate_by(const fs::path& f, uint64_t n) { fs::resize_file(f, fs::file_size(f) - n); }
void flip_byte(const fs::path& f, uint64_t at) {
  std::fstream s(f, std::ios::in | std::ios::out | std::ios::binary);
  s.seekg(static_cast<std::streamoff>(at));
  char c = 0;
  s.read(&c, 1);
  c = static_cast<char>(c ^ 0x5a);
  s.seekp(static_cast<std::streamoff>(at));
  s.write(&c, 1);
}

TEST_F(ServeFaults, DamagedDatasetIsUnavailableNamingTheFileWhileTheOthersServe) {
  struct Damage {
    const char* what;
    const char* file;
    void (*apply)(const fs::path& dir);
  };
  const Damage damages[] = {
      {"pack truncated by 1 byte", "tiles.pack", [](const fs::path& d) { truncate_by(d / "tiles.pack", 1); }},
      {"pack emptied", "tiles.pack", [](const fs::path& d) { fs::resize_file(d / "tiles.pack", 0); }},
      {"index truncated mid-entry", "tiles.idx", [](const fs::path& d) { truncate_by(d / "tiles.idx", 13); }},
      {"index header byte flipped", "tiles.idx", [](const fs::path& d) { flip_byte(d / "tiles.idx", 2); }},
      {"index entry byte flipped", "tiles.idx",
       [](const fs::path& d) { flip_byte(d / "tiles.idx", fs::file_size(d / "tiles.idx") / 2); }},
      {"index missing", "tiles.idx", [](const fs::path& d) { fs::remove(d / "tiles.idx"); }},
      {"manifest truncated", "manifest.json", [](const fs::path& d) { truncate_by(d / "manifest.json", 40); }},
      {"geometry truncated", "geometry.glb", [](const fs::path& d) { truncate_by(d / "geometry.glb", 100); }},
  };
  const fs::path good = copy("good");
  for (const auto& dmg : damages) {
    SCOPED_TRACE(dmg.what);
    const fs::path d = copy("damaged");
    dmg.apply(d);
    test::ServerProcess server({"--data", "good=" + good.string(), "--data", "bad=" + d.string()});
    EXPECT_NE(server.stderr_text().find(dmg.file), std::string::npos) << server.stderr_text();
    auto list = test::http_get(server.port(), "/api/datasets");
    ASSERT_TRUE(list && list->status == 200);
    const auto j = nlohmann::json::parse(list->body);
    ASSERT_EQ(j.size(), 2u);
    EXPECT_EQ(j[0]["name"], "good");
    EXPECT_EQ(j[0]["status"], "ok");
    EXPECT_EQ(j[1]["name"], "bad");
    EXPECT_EQ(j[1]["status"], "unavailable");
    EXPECT_NE(j[1]["error"].get<std::string>().find(dmg.file), std::string::npos) << j[1]["error"];
    for (const char* path : {"/api/datasets/bad", "/api/datasets/bad/tiles/0/p/0", "/api/datasets/bad/geometry"}) {
      auto r = test::http_get(server.port(), path);
      ASSERT_TRUE(r);
      EXPECT_EQ(r->status, 503) << path;
      EXPECT_EQ(r->header("content-type"), "application/json");
      EXPECT_NE(r->body.find(dmg.file), std::string::npos) << r->body;
    }
    auto ok = test::http_get(server.port(), "/api/datasets/good");
    ASSERT_TRUE(ok);
    EXPECT_EQ(ok->status, 200);
    auto health = test::http_get(server.port(), "/healthz");
    ASSERT_TRUE(health);
    EXPECT_EQ(health->status, 200);
    EXPECT_NE(health->body.find("unavailable: bad: "), std::string::npos) << health->body;
    // A response is counted once written; the client may read it a moment before that.
    std::optional<test::HttpResponse> metrics;
    for (int i = 0; i < 50; ++i) {
      metrics = test::http_get(server.port(), "/metrics");
      ASSERT_TRUE(metrics);
      if (metrics->body.find("cfdtiles_dataset_requests_total{dataset=\"bad\"} 3") != std::string::npos) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    EXPECT_NE(metrics->body.find("cfdtiles_dataset_up{dataset=\"bad\"} 0"), std::string::npos);
    EXPECT_NE(metrics->body.find("cfdtiles_dataset_up{dataset=\"good\"} 1"), std::string::npos);
    EXPECT_NE(metrics->body.find("cfdtiles_dataset_requests_total{dataset=\"bad\"} 3"), std::string::npos)
        << metrics->body;
    EXPECT_EQ(server.stop(SIGTERM), 0);
  }
}

TEST_F(ServeFaults, TileBytesCorruptedAfterStartGive500ForThatTileOnly) {
  const fs::path d = copy("live");
  std::string error;
  auto pack = PackReader::open(d, error);
  ASSERT_TRUE(pack) << error;
  ASSERT_GE(pack->entries().size(), 2u);
  const IndexEntry bad = pack->entries()[pack->entries().size() / 2];
  const IndexEntry good = pack->entries().front();
  pack.reset();
  test::ServerProcess server({"--data", "ds=" + d.string(), "--threads", "2"});
  auto url = [&](const IndexEntry& e, const char* quantity) {
    return "/api/datasets/ds/tiles/" + std::to_string(e.region) + "/" + quantity + "/" + std::to_string(e.lod);
  };
  // Quantity names by index, from the manifest the server sends.
  auto manifest = test::http_get(server.port(), "/api/datasets/ds");
  ASSERT_TRUE(manifest && manifest->status == 200);
  auto qname = [&](const IndexEntry& e) {
    const auto j = nlohmann::json::parse(manifest->body);
    return j.at("quantities").at(e.quantity).at("name").get<std::string>();
  };
  const std::string bad_url = url(bad, qname(bad).c_str()), good_url = url(good, qname(good).c_str());
  // Flip a byte in the middle of the stored frame (the pack file is the same inode).
  flip_byte(d / "tiles.pack", bad.offset + bad.stored_size / 2);
  for (const char* fmt : {"", "?format=raw"}) {
    auto r = test::http_get(server.port(), bad_url + fmt);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 500) << bad_url << fmt << " served corrupted bytes";
  }
  auto ok = test::http_get(server.port(), good_url + "?format=raw");
  ASSERT_TRUE(ok);
  EXPECT_EQ(ok->status, 200);
  EXPECT_EQ(server.stop(SIGTERM), 0) << server.stderr_text();
}

// Sends a request for a large body and resets the connection after reading a few bytes.
void abort_mid_response(uint16_t port, const std::string& target) {
  test::Connection c(port, 4096);
  c.send("GET " + target + " HTTP/1.1\r\nHost: x\r\n\r\n");
  char buf[64];
  (void)::recv(c.fd(), buf, sizeof buf, 0);
  linger l{1, 0};  // RST instead of FIN: the server's next write fails at once
  ::setsockopt(c.fd(), SOL_SOCKET, SO_LINGER, &l, sizeof l);
}

TEST_F(ServeFaults, ClientsVanishingMidResponseDoNotDisturbOthers) {
  const fs::path d = dir_->path() / "ds";
  test::ServerProcess server({"--data", "ds=" + d.string(), "--threads", "2"});
  const uint16_t port = server.port();
  auto expected = test::http_get(port, "/api/datasets/ds/pack");
  ASSERT_TRUE(expected && expected->status == 200);
  ASSERT_GT(expected->body.size(), 256u * 1024) << "pack too small to still be in flight";
  std::atomic<int> good{0}, wrong{0};
  std::atomic<bool> stop{false};
  std::thread normal([&] {
    while (!stop) {
      auto r = test::http_get(port, "/api/datasets/ds/pack");
      (r && r->status == 200 && r->body == expected->body ? good : wrong)++;
    }
  });
  for (int i = 0; i < 60; ++i) {
    abort_mid_response(port, i % 2 ? "/api/datasets/ds/pack" : "/api/datasets/ds/geometry");
  }
  stop = true;
  normal.join();
  EXPECT_EQ(wrong.load(), 0);
  EXPECT_GT(good.load(), 0);
  auto health = test::http_get(port, "/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
  EXPECT_EQ(server.stop(SIGTERM), 0) << server.stderr_text();
}

}  // namespace
