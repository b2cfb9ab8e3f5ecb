// GET /api/datasets/{ds}/isosurface on a real cfdtiles-serve over loopback: the CLI's bytes,
// strong ETag and 304, 400 naming the parameter, 422 over the triangle limit, 503 when the
// workers are busy, and tile requests answered while extractions run (they run off the I/O
// thread).
#include <gtest/gtest.h>

#include <poll.h>

#include <chrono>
#include <cmath>
#include <thread>

#include "http_client.hpp"
#include "iso_testkit.hpp"
#include "server_process.hpp"

namespace cfdtiles::iso {
namespace {
namespace fs = std::filesystem;
using test::Connection;
using test::http_get;
using test::ServerProcess;

class IsoServer : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    tmp_ = new testing::TempDir;
    testing::FieldCase c;
    c.max_lod = 4;
    c.p = [](const glm::dvec3& x) { return glm::length(x - glm::dvec3(30.2, 33.1, 31.7)); };
    // Many folds: an extraction of q takes long enough to be seen waiting.
    c.q = [](const glm::dvec3& x) { return std::sin(x.x * 0.9) * std::sin(x.y * 0.8) * std::sin(x.z * 0.7); };
    testing::build_field(c, tmp_->path() / "ds");
    server_ = new ServerProcess({"--data", (tmp_->path() / "ds").string(), "--threads", "1", "--iso-workers", "1",
                                 "--iso-queue", "8", "--iso-max-triangles", "2000000"});
  }
  static void TearDownTestSuite() {
    delete server_;
    delete tmp_;
  }
  static uint16_t port() { return server_->port(); }
  static inline testing::TempDir* tmp_ = nullptr;
  static inline ServerProcess* server_ = nullptr;
};

TEST_F(IsoServer, SameBytesAsTheCliWithStrongEtagAndCaching) {
  const fs::path cli = tmp_->path() / "cli.glb";
  std::string err;
  ASSERT_EQ(testing::run_program({"cfdtiles-preprocess", "isosurface", (tmp_->path() / "ds").string(), "--quantity",
                                  "p", "--value", "18.5", "--lod", "3", "--color-by", "q", "--bounds",
                                  "0,0,0,40,64,64", "-o", cli.string()},
                                 err),
            0)
      << err;
  const std::string url = "/api/datasets/ds/isosurface?quantity=p&value=18.5&lod=3&colorBy=q&bounds=0%2C0,0,40,64,64";
  const auto r = http_get(port(), url);
  ASSERT_TRUE(r);
  ASSERT_EQ(r->status, 200) << r->body;
  EXPECT_EQ(r->header("content-type"), "model/gltf-binary");
  EXPECT_NE(r->header("cache-control").find("immutable"), std::string::npos);
  const std::string etag = r->header("etag");
  ASSERT_FALSE(etag.empty());
  EXPECT_EQ(etag.front(), '"');  // strong: no W/
  EXPECT_TRUE(r->body == testing::read_file(cli)) << r->body.size();
  // Again: from the cache, the same; with the ETag: 304 without a body.
  const auto again = http_get(port(), url);
  ASSERT_TRUE(again);
  EXPECT_EQ(again->header("etag"), etag);
  EXPECT_TRUE(again->body == r->body);
  const auto cond = http_get(port(), url, "If-None-Match: " + etag + "\r\n");
  ASSERT_TRUE(cond);
  EXPECT_EQ(cond->status, 304);
  EXPECT_TRUE(cond->body.empty());
  // The same surface asked for otherwise (the time named, parameters reordered): same ETag.
  const auto same = http_get(port(), "/api/datasets/ds/isosurface?time=0&lod=3&value=18.50&quantity=p&colorBy=q&bounds=0,0,0,40,64,64");
  ASSERT_TRUE(same);
  EXPECT_EQ(same->header("etag"), etag);
  // Another value: another ETag.
  const auto other = http_get(port(), "/api/datasets/ds/isosurface?quantity=p&value=18.25&lod=3");
  ASSERT_TRUE(other);
  EXPECT_EQ(other->status, 200);
  EXPECT_NE(other->header("etag"), etag);
  // HEAD: the length, no body.
  const auto head = test::http_request(port(), "HEAD", url);
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
  EXPECT_EQ(head->header("content-length"), std::to_string(r->body.size()));
}

TEST_F(IsoServer, BadParametersAre400NamingTheParameter) {
  const std::string base = "/api/datasets/ds/isosurface?";
  const std::pair<std::string, std::string> cases[] = {
      {"value=1&lod=1", "quantity"},
      {"quantity=nope&value=1&lod=1", "quantity"},
      {"quantity=_flags&value=1&lod=1", "quantity"},
      {"quantity=p&lod=1", "value"},
      {"quantity=p&value=abc&lod=1", "value"},
      {"quantity=p&value=nan&lod=1", "value"},
      {"quantity=p&value=1", "lod"},
      {"quantity=p&value=1&lod=-1", "lod"},
      {"quantity=p&value=1&lod=9", "lod"},
      {"quantity=p&value=1&lod=1&time=9", "time"},
      {"quantity=p&value=1&lod=1&bounds=1,2,3", "bounds"},
      {"quantity=p&value=1&lod=1&bounds=5,0,0,1,1,1", "bounds"},
      {"quantity=p&value=1&lod=1&colorBy=zz", "colorBy"},
      {"quantity=p%ZZ&value=1&lod=1", "quantity"},
  };
  for (const auto& [query, param] : cases) {
    const auto r = http_get(port(), base + query);
    ASSERT_TRUE(r) << query;
    EXPECT_EQ(r->status, 400) << query << " " << r->body;
    EXPECT_EQ(r->header("content-type"), "application/json");
    EXPECT_NE(r->body.find("\"parameter\":\"" + param + "\""), std::string::npos) << query << " " << r->body;
    EXPECT_NE(r->body.find("\"detail\":\"" + param + ": "), std::string::npos) << query << " " << r->body;
  }
  const auto missing = http_get(port(), "/api/datasets/nods/isosurface?quantity=p&value=1&lod=1");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
}

TEST_F(IsoServer, TileRequestsAreAnsweredWhileExtractionsRun) {
  // One I/O thread, one iso worker: four extractions queue up behind each other.
  std::vector<std::unique_ptr<Connection>> iso;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < 4; ++i) {
    iso.push_back(std::make_unique<Connection>(port()));
    ASSERT_TRUE(iso.back()->send("GET /api/datasets/ds/isosurface?quantity=q&lod=4&value=0.0" + std::to_string(i + 1) +
                                 " HTTP/1.1\r\nHost: x\r\n\r\n"));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const auto tile_sent = std::chrono::steady_clock::now();
  const auto tile = http_get(port(), "/api/datasets/ds/tiles/0/p/2");
  const auto tile_done = std::chrono::steady_clock::now();
  ASSERT_TRUE(tile);
  EXPECT_EQ(tile->status, 200);
  std::vector<double> iso_done;
  for (auto& c : iso) {
    const auto r = c->read_response(false, 60000);
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200) << r->body.substr(0, 200);
    iso_done.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  const double tile_s = std::chrono::duration<double>(tile_done - tile_sent).count();
  const double tile_at = std::chrono::duration<double>(tile_done - t0).count();
  std::printf("tile answered in %.4f s at %.3f s; the four extractions done at %.3f .. %.3f s\n", tile_s, tile_at,
              iso_done.front(), iso_done.back());
  EXPECT_LT(tile_at, iso_done.back());  // it did not wait for the queue
  EXPECT_LT(tile_s, 0.5 * (iso_done.back() - iso_done.front()) + 0.05);
}

TEST(IsoServerLimits, OverTheTriangleLimitIs422AndBusyWorkersAre503) {
  testing::TempDir tmp;
  testing::FieldCase c;
  c.max_lod = 4;
  c.p = [](const glm::dvec3& x) { return std::sin(x.x * 0.9) * std::sin(x.y * 0.8) * std::sin(x.z * 0.7); };
  testing::build_field(c, tmp.path() / "ds");
  ServerProcess server({"--data", (tmp.path() / "ds").string(), "--iso-workers", "1", "--iso-queue", "0"});
  const auto small = http_get(server.port(), "/api/datasets/ds/isosurface?quantity=p&value=0.1&lod=2");
  ASSERT_TRUE(small);
  EXPECT_EQ(small->status, 200) << small->body;
  // The estimate from the manifest: 64 regions straddle the value, 2 x 16^2 each.
  ServerProcess strict({"--data", (tmp.path() / "ds").string(), "--iso-max-triangles", "1000"});
  const auto over = http_get(strict.port(), "/api/datasets/ds/isosurface?quantity=p&value=0.1&lod=4");
  ASSERT_TRUE(over);
  EXPECT_EQ(over->status, 422) << over->body;
  EXPECT_NE(over->body.find("\"estimate\":32768"), std::string::npos) << over->body;
  EXPECT_NE(over->body.find("\"limit\":1000"), std::string::npos) << over->body;
  // Busy: one worker, no queue; a second extraction while the first runs gets 503.
  Connection a(server.port()), b(server.port());
  ASSERT_TRUE(a.send("GET /api/datasets/ds/isosurface?quantity=p&value=0.2&lod=4 HTTP/1.1\r\nHost: x\r\n\r\n"));
  std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_TRUE(b.send("GET /api/datasets/ds/isosurface?quantity=p&value=0.3&lod=4 HTTP/1.1\r\nHost: x\r\n\r\n"));
  const auto rb = b.read_response(false, 30000), ra = a.read_response(false, 30000);
  ASSERT_TRUE(ra);
  ASSERT_TRUE(rb);
  // Whichever the server read first is made; the other is refused.
  const auto& refused = ra->status == 503 ? *ra : *rb;
  EXPECT_EQ(std::min(ra->status, rb->status), 200) << ra->body.substr(0, 200) << rb->body.substr(0, 200);
  EXPECT_EQ(refused.status, 503) << refused.body.substr(0, 200);
  EXPECT_EQ(refused.header("retry-after"), "1");
}

}  // namespace
}  // namespace cfdtiles::iso
