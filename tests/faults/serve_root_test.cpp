// cfdtiles-serve --data-root against datasets written by the real builder, published, rebuilt,
// removed and damaged while it runs: each change is served (or dropped) within 2 s, responses
// already in flight finish from the files they started with, and requests made during a
// republish all succeed with bytes that match their ETag.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>

#include "cfdtiles/hash.hpp"
#include "http_client.hpp"
#include "process.hpp"
#include "server_process.hpp"
#include "temp_dir.hpp"

namespace {

using namespace cfdtiles;
using namespace cfdtiles::faults;
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// Two datasets of the same grid with different values ("a" and "b": other cells).
class ServeRoot : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new test::TempDir("serve-root");
    for (const char* name : {"a", "b"}) {
      const fs::path c = dir_->path() / (std::string("case-") + name);
      const std::string cells = name[0] == 'a' ? "32,24,16" : "30,24,16";
      ASSERT_EQ(run({bin("cfdtiles-synth").string(), c.string(), "--cells", cells, "-q"}, dir_->path() / "synth"), 0);
      ASSERT_EQ(run(build_argv(c, dir_->path() / name, {"--zstd-level", "1"}, 4), dir_->path() / "build"), 0)
          << read_text(dir_->path() / "build.err");
    }
  }
  static void TearDownTestSuite() { delete dir_; }
  void SetUp() override {
    root_ = dir_->path() / ("root-" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  // Publishes dataset `which` as root/name the way `build` does: written beside, renamed in.
  void publish(const char* which, const std::string& name) {
    const fs::path tmp = root_ / (name + ".tmp-4242");
    fs::remove_all(tmp);
    fs::copy(dir_->path() / which, tmp);
    if (fs::exists(root_ / name)) {
      fs::rename(root_ / name, root_ / (name + ".old.tmp-4243"));
      fs::rename(tmp, root_ / name);
      fs::remove_all(root_ / (name + ".old.tmp-4243"));
    } else {
      fs::rename(tmp, root_ / name);
    }
  }
  // Seconds until `path` answers `status` (fails the test past `limit_s`).
  static double wait_for(uint16_t port, const std::string& path, int status, double limit_s = 5) {
    const auto t0 = Clock::now();
    for (;;) {
      auto r = test::http_get(port, path);
      const double s = std::chrono::duration<double>(Clock::now() - t0).count();
      if (r && r->status == status) return s;
      if (s > limit_s) {
        ADD_FAILURE() << path << " did not answer " << status << " within " << limit_s << " s (last "
                      << (r ? r->status : 0) << ")";
        return s;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  static test::TempDir* dir_;
  fs::path root_;
};
test::TempDir* ServeRoot::dir_ = nullptr;

TEST_F(ServeRoot, PublishedIsServedAndRemovedIsGoneWithinTwoSeconds) {
  fs::create_directories(root_ / ".hidden");
  fs::copy(dir_->path() / "a", root_ / ".hidden" / "x");
  fs::copy(dir_->path() / "a", root_ / "half.tmp-99");  // a build in progress
  test::ServerProcess server({"--data-root", root_.string()});
  auto list = test::http_get(server.port(), "/api/datasets");
  ASSERT_TRUE(list);
  EXPECT_EQ(nlohmann::json::parse(list->body).size(), 0u) << list->body;

  publish("a", "wind");
  EXPECT_LE(wait_for(server.port(), "/api/datasets/wind", 200), 2.0);
  publish("b", "other");
  EXPECT_LE(wait_for(server.port(), "/api/datasets/other", 200), 2.0);
  list = test::http_get(server.port(), "/api/datasets");
  const auto j = nlohmann::json::parse(list->body);
  ASSERT_EQ(j.size(), 2u) << list->body;  // hidden and *.tmp-* folders are not datasets
  EXPECT_EQ(j[0]["name"], "other");
  EXPECT_EQ(j[1]["name"], "wind");

  fs::remove_all(root_ / "wind");
  EXPECT_LE(wait_for(server.port(), "/api/datasets/wind", 404), 2.0);
  EXPECT_EQ(test::http_get(server.port(), "/api/datasets/other")->status, 200);
  EXPECT_EQ(server.stop(SIGTERM), 0);
}

TEST_F(ServeRoot, RebuiltIsServedWithNewEtagsWhileAResponseInFlightFinishesFromTheOldFiles) {
  publish("a", "wind");
  test::ServerProcess server({"--data-root", root_.string(), "--threads", "2"});
  auto before = test::http_get(server.port(), "/api/datasets/wind");
  ASSERT_TRUE(before && before->status == 200);
  const std::string old_etag = before->header("etag");
  std::string old_pack;
  {
    std::ifstream f(root_ / "wind" / "tiles.pack", std::ios::binary);
    old_pack.assign(std::istreambuf_iterator<char>(f), {});
  }
  // A slow client (tiny receive window) asks for the whole pack, then reads it after the swap.
  test::Connection slow(server.port(), 4096);
  ASSERT_TRUE(slow.send("GET /api/datasets/wind/pack HTTP/1.1\r\nHost: t\r\n\r\n"));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));

  publish("b", "wind");
  const auto t0 = Clock::now();
  for (;;) {
    auto r = test::http_get(server.port(), "/api/datasets/wind");
    ASSERT_TRUE(r);
    if (r->status == 200 && r->header("etag") != old_etag) break;
    ASSERT_LT(std::chrono::duration<double>(Clock::now() - t0).count(), 2.0) << "rebuild not served in 2 s";
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  auto slow_r = slow.read_response(false, 20000);
  ASSERT_TRUE(slow_r);
  EXPECT_EQ(slow_r->status, 200);
  EXPECT_TRUE(slow_r->body == old_pack) << "the in-flight pack is not the old one, byte for byte";
  auto pack = test::http_get(server.port(), "/api/datasets/wind/pack");
  EXPECT_NE(pack->body, old_pack);
  EXPECT_EQ(server.stop(SIGTERM), 0);
}

TEST_F(ServeRoot, PackTruncatedUnderARunningServerMakesThatDatasetUnavailable) {
  publish("a", "wind");
  publish("b", "other");
  test::ServerProcess server({"--data-root", root_.string()});
  ASSERT_EQ(test::http_get(server.port(), "/api/datasets/wind")->status, 200);
  fs::resize_file(root_ / "wind" / "tiles.pack", fs::file_size(root_ / "wind" / "tiles.pack") / 2);
  EXPECT_LE(wait_for(server.port(), "/api/datasets/wind/tiles/0/p/0", 503), 2.0);
  auto r = test::http_get(server.port(), "/api/datasets/wind");
  EXPECT_NE(r->body.find("tiles.pack"), std::string::npos) << r->body;
  EXPECT_EQ(test::http_get(server.port(), "/api/datasets/other")->status, 200);
  // Repaired (republished): served again.
  publish("a", "wind");
  EXPECT_LE(wait_for(server.port(), "/api/datasets/wind", 200), 2.0);
  EXPECT_EQ(server.stop(SIGTERM), 0);
}

TEST_F(ServeRoot, RepublishingUnderLoadGivesNoErrorsAndBytesThatMatchTheirEtag) {
  publish("a", "wind");
  test::ServerProcess server({"--data-root", root_.string(), "--threads", "2", "--cache", "0"});
  std::atomic<bool> done{false};
  std::atomic<int> ok{0}, errors{0}, mismatched{0};
  std::mutex mu;
  std::string first_error;
  auto load = [&] {
    while (!done) {
      for (const char* path : {"/api/datasets/wind/tiles/0/p/4", "/api/datasets/wind/tiles/1/U/3",
                               "/api/datasets/wind/index"}) {
        auto r = test::http_get(server.port(), path);
        if (!r || r->status != 200) {
          if (++errors == 1) {
            std::lock_guard lock(mu);
            first_error = std::string(path) + ": " + (r ? std::to_string(r->status) + " " + r->body : "no response");
          }
          continue;
        }
        ++ok;
        // A tile's ETag is the XXH64 of its bytes: a body mixing two versions cannot match it.
        if (std::string(path).find("/tiles/") != std::string::npos) {
          const uint64_t h = xxh64(std::span(reinterpret_cast<const uint8_t*>(r->body.data()), r->body.size()));
          char want[24];
          std::snprintf(want, sizeof want, "\"%016llx\"", static_cast<unsigned long long>(h));
          if (r->header("etag") != want) ++mismatched;
        }
      }
    }
  };
  std::thread t1(load), t2(load);
  for (int i = 0; i < 6; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    publish(i % 2 ? "a" : "b", "wind");
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  done = true;
  t1.join();
  t2.join();
  EXPECT_GT(ok.load(), 50);
  EXPECT_EQ(errors.load(), 0) << "first: " << first_error;
  EXPECT_EQ(mismatched.load(), 0);
  EXPECT_EQ(server.stop(SIGTERM), 0);
}

}  // namespace
