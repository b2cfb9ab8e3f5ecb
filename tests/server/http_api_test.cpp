// Every endpoint of the real server over loopback: bodies, headers, 304, HEAD, Range,
// JSON errors, CORS, keep-alive and pipelining.
#include <chrono>
#include <cstring>
#include <nlohmann/json.hpp>
#include <thread>

#include "cfdtiles/codec.hpp"
#include "serve_fixture.hpp"

namespace {

using namespace cfdtiles;
using namespace cfdtiles::test;

class HttpApi : public ServedDataset {};

TEST_F(HttpApi, DatasetsAndManifest) {
  auto list = http_get(port(), "/api/datasets");
  ASSERT_TRUE(list);
  EXPECT_EQ(list->status, 200);
  EXPECT_EQ(list->header("content-type"), "application/json");
  const auto j = nlohmann::json::parse(list->body);
  EXPECT_EQ(j.at(0).at("name"), "ds");
  EXPECT_EQ(j.at(0).at("tiles"), kFixtureTiles);

  auto m = http_get(port(), "/api/datasets/ds");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->status, 200);
  EXPECT_EQ(m->header("cache-control"), "no-cache");
  std::string error;
  ASSERT_TRUE(parse_manifest(m->body, error)) << error;
  const std::string etag = m->header("etag");
  ASSERT_FALSE(etag.empty());
  auto again = http_get(port(), "/api/datasets/ds", "If-None-Match: " + etag + "\r\n");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 304);
  EXPECT_TRUE(again->body.empty());
}

TEST_F(HttpApi, TilesStoredAndRawMatchWhatWasWritten) {
  for (const auto& [key, t] : data_->tiles) {
    const auto& q = data_->manifest.quantities[key.quantity];
    const std::string url = tile_url(key.region, q.name, key.lod);
    auto stored = http_get(port(), url);
    ASSERT_TRUE(stored);
    ASSERT_EQ(stored->status, 200) << url << " " << stored->body;
    ASSERT_EQ(stored->body, std::string(t.stored.begin(), t.stored.end())) << url;
    EXPECT_EQ(stored->header("cache-control"), "public, max-age=31536000, immutable");
    EXPECT_EQ(stored->header("access-control-allow-origin"), "*");
    EXPECT_EQ(stored->header("x-tile-encoding"), encoding_name(q.encoding));
    std::vector<float> values;
    const std::vector<uint8_t> frame(stored->body.begin(), stored->body.end());
    ASSERT_EQ(decode_tile(frame, t.entry.raw_size, q.encoding, q.shuffle, std::stod(stored->header("x-tile-min")),
                          std::stod(stored->header("x-tile-max")), values),
              std::errc{});

    auto raw = http_get(port(), url + "?format=raw");
    ASSERT_TRUE(raw);
    ASSERT_EQ(raw->status, 200);
    if (q.encoding == Encoding::u8) {
      EXPECT_EQ(raw->body, std::string(t.flags.begin(), t.flags.end()));
      EXPECT_EQ(raw->header("x-tile-dtype"), "uint8");
    } else {
      std::vector<float> got(raw->body.size() / 4);
      std::memcpy(got.data(), raw->body.data(), got.size() * 4);
      EXPECT_EQ(got, values) << url;  // stored bytes and raw agree exactly
      if (q.encoding == Encoding::f32) {
        EXPECT_EQ(got, t.values) << url;
      }
      EXPECT_EQ(raw->header("x-tile-dtype"), "float32");
    }
  }
}

TEST_F(HttpApi, HeadRangeAndConditionalTile) {
  const auto& t = data_->tiles.at(TileKey{0, 3, 1, 2});
  const std::string full(t.stored.begin(), t.stored.end());
  const std::string url = tile_url(3, "U", 2);
  auto head = http_request(port(), "HEAD", url);
  ASSERT_TRUE(head);
  EXPECT_EQ(head->status, 200);
  EXPECT_EQ(head->header("content-length"), std::to_string(full.size()));
  EXPECT_TRUE(head->body.empty());
  const std::string etag = head->header("etag");
  auto part = http_get(port(), url, "Range: bytes=4-11\r\n");
  ASSERT_TRUE(part);
  EXPECT_EQ(part->status, 206);
  EXPECT_EQ(part->body, full.substr(4, 8));
  EXPECT_EQ(part->header("content-range"), "bytes 4-11/" + std::to_string(full.size()));
  auto tail = http_get(port(), url, "Range: bytes=-3\r\n");
  ASSERT_TRUE(tail);
  EXPECT_EQ(tail->body, full.substr(full.size() - 3));
  auto open_end = http_get(port(), url, "Range: bytes=10-\r\n");
  ASSERT_TRUE(open_end);
  EXPECT_EQ(open_end->body, full.substr(10));
  auto bad = http_get(port(), url, "Range: bytes=999999-\r\n");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 416);
  EXPECT_EQ(bad->header("content-range"), "bytes */" + std::to_string(full.size()));
  auto cached = http_get(port(), url, "If-None-Match: " + etag + "\r\nRange: bytes=0-1\r\n");
  ASSERT_TRUE(cached);
  EXPECT_EQ(cached->status, 304);
  auto geo = http_get(port(), "/api/datasets/ds/geometry", "Range: bytes=0-3\r\n");
  ASSERT_TRUE(geo);
  EXPECT_EQ(geo->status, 206);
  EXPECT_EQ(geo->body, "glTF");
  EXPECT_EQ(geo->header("content-type"), "model/gltf-binary");
  auto geo_full = http_get(port(), "/api/datasets/ds/geometry");
  ASSERT_TRUE(geo_full);
  EXPECT_EQ(geo_full->body, std::string(data_->glb.begin(), data_->glb.end()));
}

TEST_F(HttpApi, IndexPackHealthMetricsStatic) {
  auto idx = http_get(port(), "/api/datasets/ds/index");
  ASSERT_TRUE(idx);
  EXPECT_EQ(idx->body.substr(0, 8), "CFDTIDX1");
  // Static-hosting parity: a client can find a tile in the index and fetch it by Range.
  const auto& e = data_->tiles.begin()->second.entry;
  auto pack = http_get(
      port(), "/api/datasets/ds/pack",
      "Range: bytes=" + std::to_string(e.offset) + "-" + std::to_string(e.offset + e.stored_size - 1) + "\r\n");
  ASSERT_TRUE(pack);
  EXPECT_EQ(pack->status, 206);
  EXPECT_EQ(pack->body,
            std::string(data_->tiles.begin()->second.stored.begin(), data_->tiles.begin()->second.stored.end()));
  auto health = http_get(port(), "/healthz");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->body, "ok\n");
  // A request is counted once its last byte is written, which may be just after the client
  // has it: poll briefly.
  const std::string counted = "cfdtiles_requests_total{route=\"healthz\",status=\"200\"}";
  std::optional<HttpResponse> metrics;
  for (int i = 0; i < 100; ++i) {
    metrics = http_get(port(), "/metrics");
    ASSERT_TRUE(metrics);
    if (metrics->body.find(counted) != std::string::npos) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_NE(metrics->body.find(counted), std::string::npos) << metrics->body;
  // At least this connection is open (others may still be closing).
  const size_t open_at = metrics->body.find("\ncfdtiles_open_connections ");
  ASSERT_NE(open_at, std::string::npos) << metrics->body;
  EXPECT_GE(std::stoi(metrics->body.substr(open_at + 27)), 1);
  EXPECT_NE(metrics->body.find("cfdtiles_request_duration_seconds_count"), std::string::npos);
  auto index = http_get(port(), "/");
  ASSERT_TRUE(index);
  EXPECT_EQ(index->status, 200);
  EXPECT_EQ(index->header("content-type"), "text/html; charset=utf-8");
  EXPECT_FALSE(index->header("last-modified").empty());
  auto js = http_get(port(), "/main.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->header("content-type"), "text/javascript; charset=utf-8");
  auto revalidated = http_get(port(), "/main.js", "If-None-Match: " + js->header("etag") + "\r\n");
  ASSERT_TRUE(revalidated);
  EXPECT_EQ(revalidated->status, 304);
}

TEST_F(HttpApi, JsonErrors) {
  struct Case {
    const char* method;
    const char* target;
    int status;
  };
  for (const Case& c : {Case{"GET", "/api/datasets/ds/tiles/x/p/0", 400}, Case{"GET", "/api/datasets/nope", 404},
                        Case{"GET", "/api/datasets/ds/tiles/0/p/7", 404}, Case{"GET", "/nope.html", 404},
                        Case{"POST", "/api/datasets", 405}, Case{"PUT", "/x", 405}, Case{"DELETE", "/", 405}}) {
    auto r = http_request(port(), c.method, c.target);
    ASSERT_TRUE(r) << c.target;
    EXPECT_EQ(r->status, c.status) << c.method << " " << c.target;
    EXPECT_EQ(r->header("content-type"), "application/json");
    const auto j = nlohmann::json::parse(r->body);
    EXPECT_TRUE(j.contains("error") && j.contains("detail")) << r->body;
    if (c.status == 405) {
      EXPECT_EQ(r->header("allow"), "GET, HEAD, OPTIONS");
    }
  }
  auto pre = http_request(port(), "OPTIONS", tile_url(0, "p", 0),
                          "Origin: http://viewer\r\nAccess-Control-Request-Method: GET\r\n"
                          "Access-Control-Request-Headers: range\r\n");
  ASSERT_TRUE(pre);
  EXPECT_EQ(pre->status, 204);
  EXPECT_EQ(pre->header("access-control-allow-origin"), "*");
  EXPECT_NE(pre->header("access-control-allow-headers").find("Range"), std::string::npos);
}

TEST_F(HttpApi, KeepAliveAndPipelining) {
  Connection c(port());
  for (int i = 0; i < 5; ++i) {
    ASSERT_TRUE(c.send("GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n"));
    auto r = c.read_response();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 200);
  }
  // 40 requests in one write: answered in order, one at a time.
  std::string burst;
  for (int i = 0; i < 40; ++i) burst += "GET " + tile_url(1, "p", i % 3) + " HTTP/1.1\r\nHost: x\r\n\r\n";
  ASSERT_TRUE(c.send(burst));
  for (int i = 0; i < 40; ++i) {
    auto r = c.read_response();
    ASSERT_TRUE(r) << i;
    const auto& t = data_->tiles.at(TileKey{0, 1, 0, static_cast<uint8_t>(i % 3)});
    EXPECT_EQ(r->body, std::string(t.stored.begin(), t.stored.end())) << i;
  }
  ASSERT_TRUE(c.send("GET /healthz HTTP/1.0\r\n\r\n"));  // HTTP/1.0: closed after the answer
  auto last = c.read_response();
  ASSERT_TRUE(last);
  EXPECT_EQ(last->status, 200);
  EXPECT_TRUE(c.closed_by_peer(3000));
}

}  // namespace
