// The pure handler on a real dataset, without sockets: every endpoint, conditional and
// range requests, id checks, framing refusals and static-file confinement.
#include "cfdtiles/server/handler.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/server/http_util.hpp"
#include "dataset_fixture.hpp"
#include "temp_dir.hpp"

namespace {

using namespace cfdtiles;
using namespace cfdtiles::server;
namespace http = boost::beast::http;

std::string body_of(const Response& res) {
  const auto& b = res.body();
  if (!b.file) return std::string(reinterpret_cast<const char*>(b.data), b.size);
  std::string out(b.size, '\0');
  EXPECT_EQ(::pread(b.file->fd(), out.data(), b.size, static_cast<off_t>(b.offset)), static_cast<ssize_t>(b.size));
  return out;
}

class HandlerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    data_ = test::write_fixture_dataset(dir_.path() / "ds");
    std::string error;
    auto c = Catalog::load({DatasetSpec{"ds", dir_.path() / "ds"}}, error);
    ASSERT_TRUE(c) << error;
    catalog_.emplace(std::move(*c));
    const auto web = dir_.path() / "web";
    std::filesystem::create_directories(web / "sub");
    std::ofstream(web / "index.html") << "<!doctype html><title>cfdtiles</title>\n";
    std::ofstream(web / "app.mjs") << "export const x = 1;\n";
    std::ofstream(web / "sub" / "index.html") << "sub\n";
    std::ofstream(web / ".secret") << "hidden\n";
    std::ofstream(dir_.path() / "outside.txt") << "outside the web root\n";
    std::filesystem::create_symlink(dir_.path() / "outside.txt", web / "link.txt");
    std::filesystem::create_directory_symlink(dir_.path(), web / "uplink");
    auto s = StaticFiles::open(web, error);
    ASSERT_TRUE(s) << error;
    web_.emplace(std::move(*s));
    ctx_.emplace(Context{*catalog_, cache_, metrics_, &*web_});
  }

  Reply get(std::string_view target, std::initializer_list<std::pair<std::string, std::string>> headers = {},
            http::verb method = http::verb::get) {
    Request req;
    req.method(method);
    req.target(target);
    req.version(11);
    req.set(http::field::host, "localhost");
    for (const auto& [k, v] : headers) req.insert(k, v);
    return handle(req, *ctx_);
  }

  std::string tile_url(uint32_t region, const char* q, int lod) {
    return "/api/datasets/ds/tiles/" + std::to_string(region) + "/" + q + "/" + std::to_string(lod);
  }

  test::TempDir dir_{"server-handler"};
  test::FixtureDataset data_;
  std::optional<Catalog> catalog_;
  std::optional<StaticFiles> web_;
  TileCache cache_{1 << 20};
  Metrics metrics_;
  std::optional<Context> ctx_;
};

TEST_F(HandlerTest, DatasetListAndManifest) {
  Reply list = get("/api/datasets");
  ASSERT_EQ(list.res.result_int(), 200u);
  const auto j = nlohmann::json::parse(body_of(list.res));
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["name"], "ds");
  EXPECT_EQ(j[0]["cells"], 4242);
  EXPECT_EQ(j[0]["regions"], 3);
  EXPECT_EQ(j[0]["quantities"].size(), 4u);

  Reply m = get("/api/datasets/ds");
  ASSERT_EQ(m.res.result_int(), 200u);
  EXPECT_EQ(m.res[http::field::cache_control], "no-cache");
  EXPECT_EQ(m.res[http::field::content_type], "application/json");
  std::string error;
  ASSERT_TRUE(parse_manifest(body_of(m.res), error)) << error;
  const std::string etag(m.res[http::field::etag]);
  ASSERT_FALSE(etag.empty());
  Reply again = get("/api/datasets/ds", {{"If-None-Match", etag}});
  EXPECT_EQ(again.res.result_int(), 304u);
  EXPECT_EQ(again.res.body().size, 0u);
  EXPECT_EQ(again.res[http::field::etag], etag);
}

TEST_F(HandlerTest, StoredTileIsThePackFrame) {
  for (const auto& [key, t] : data_.tiles) {
    const auto& q = data_.manifest.quantities[key.quantity];
    Reply r = get(tile_url(key.region, q.name.c_str(), key.lod));
    ASSERT_EQ(r.res.result_int(), 200u) << body_of(r.res);
    EXPECT_EQ(body_of(r.res), std::string(t.stored.begin(), t.stored.end()));
    EXPECT_EQ(r.res[http::field::etag], quoted_etag(t.entry.hash));
    EXPECT_EQ(r.res[http::field::cache_control], "public, max-age=31536000, immutable");
    EXPECT_EQ(r.res[http::field::content_type], "application/octet-stream");
    const int n = (1 << key.lod) + 2;
    EXPECT_EQ(r.res["X-Tile-Shape"], std::to_string(n) + "," + std::to_string(n) + "," + std::to_string(n) + "," +
                                         std::to_string(q.components));
    EXPECT_EQ(r.res["X-Tile-Encoding"], encoding_name(q.encoding));
    EXPECT_EQ(r.res["X-Tile-Dtype"], dtype_name(q.encoding));
    EXPECT_EQ(r.res["X-Tile-Shuffle"], q.shuffle ? "1" : "0");
    EXPECT_DOUBLE_EQ(std::stod(std::string(r.res["X-Tile-Min"])), t.entry.min);
    EXPECT_DOUBLE_EQ(std::stod(std::string(r.res["X-Tile-Max"])), t.entry.max);
  }
  EXPECT_EQ(metrics_.cache_misses(), static_cast<uint64_t>(test::kFixtureTiles));
  get(tile_url(0, "p", 1));
  EXPECT_EQ(metrics_.cache_hits(), 1u);
}

TEST_F(HandlerTest, RawTileDecodesToWrittenValues) {
  for (const auto& [key, t] : data_.tiles) {
    const auto& q = data_.manifest.quantities[key.quantity];
    Reply r = get(tile_url(key.region, q.name.c_str(), key.lod) + "?format=raw");
    ASSERT_EQ(r.res.result_int(), 200u) << body_of(r.res);
    const std::string body = body_of(r.res);
    if (q.encoding == Encoding::u8) {
      EXPECT_EQ(r.res["X-Tile-Dtype"], "uint8");
      EXPECT_EQ(body, std::string(t.flags.begin(), t.flags.end()));
      continue;
    }
    EXPECT_EQ(r.res["X-Tile-Dtype"], "float32");
    ASSERT_EQ(body.size(), t.values.size() * 4);
    std::vector<float> got(t.values.size());
    std::memcpy(got.data(), body.data(), body.size());
    std::vector<float> decoded;
    ASSERT_EQ(decode_tile(t.stored, t.entry.raw_size, q.encoding, q.shuffle, t.entry.min, t.entry.max, decoded),
              std::errc{});
    EXPECT_EQ(got, decoded);
    if (q.encoding == Encoding::f32) {
      EXPECT_EQ(got, t.values);
    }
    const double tol = q.encoding == Encoding::q16 ? (t.entry.max - t.entry.min) / 65535.0 : 0.02;
    for (size_t i = 0; i < got.size(); ++i) ASSERT_NEAR(got[i], t.values[i], tol) << i;
    EXPECT_NE(r.res[http::field::etag], quoted_etag(t.entry.hash));  // another representation
  }
}

TEST_F(HandlerTest, RangesAndConditionals) {
  const auto& t = data_.tiles.at(TileKey{0, 1, 0, 2});
  const std::string full(t.stored.begin(), t.stored.end());
  const std::string url = tile_url(1, "p", 2);
  Reply r = get(url, {{"Range", "bytes=0-9"}});
  ASSERT_EQ(r.res.result_int(), 206u);
  EXPECT_EQ(body_of(r.res), full.substr(0, 10));
  EXPECT_EQ(r.res[http::field::content_range], "bytes 0-9/" + std::to_string(full.size()));
  r = get(url, {{"Range", "bytes=-5"}});
  ASSERT_EQ(r.res.result_int(), 206u);
  EXPECT_EQ(body_of(r.res), full.substr(full.size() - 5));
  r = get(url, {{"Range", "bytes=" + std::to_string(full.size()) + "-"}});
  EXPECT_EQ(r.res.result_int(), 416u);
  EXPECT_EQ(r.res[http::field::content_range], "bytes */" + std::to_string(full.size()));
  const std::string etag = quoted_etag(t.entry.hash);
  r = get(url, {{"Range", "bytes=0-9"}, {"If-None-Match", etag}});
  EXPECT_EQ(r.res.result_int(), 304u);  // If-None-Match wins
  r = get(url, {{"Range", "bytes=0-9"}, {"If-Range", "\"stale\""}});
  EXPECT_EQ(r.res.result_int(), 200u);
  EXPECT_EQ(body_of(r.res), full);
  r = get(url, {{"Range", "bytes=0-9"}, {"If-Range", etag}});
  EXPECT_EQ(r.res.result_int(), 206u);
  r = get(url, {{"If-None-Match", "\"other\", " + etag}});
  EXPECT_EQ(r.res.result_int(), 304u);

  Reply g = get("/api/datasets/ds/geometry", {{"Range", "bytes=0-3"}});
  ASSERT_EQ(g.res.result_int(), 206u);
  EXPECT_EQ(body_of(g.res), "glTF");
  EXPECT_EQ(g.res[http::field::content_type], "model/gltf-binary");
  Reply p = get("/api/datasets/ds/pack", {{"Range", "bytes=0-7"}});
  ASSERT_EQ(p.res.result_int(), 206u);
  EXPECT_EQ(body_of(p.res), "CFDTPACK");
  Reply i = get("/api/datasets/ds/index");
  ASSERT_EQ(i.res.result_int(), 200u);
  EXPECT_EQ(body_of(i.res).substr(0, 8), "CFDTIDX1");
  EXPECT_EQ(body_of(i.res).size(), 64u + 64u * test::kFixtureTiles);
}

TEST_F(HandlerTest, IdsCheckedAgainstTheManifest) {
  auto status = [&](const std::string& target) { return get(target).res.result_int(); };
  EXPECT_EQ(status("/api/datasets/ds/tiles/abc/p/0"), 400u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/-1/p/0"), 400u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/+1/p/0"), 400u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/1.0/p/0"), 400u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/99999999999/p/0"), 400u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/0/p/x"), 400u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/0/p/0?format=png"), 400u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/0/p/0?time=x"), 404u);  // a name the dataset does not have
  EXPECT_EQ(status("/api/datasets/ds/tiles/2/p/0"), 404u);  // empty region
  EXPECT_EQ(status("/api/datasets/ds/tiles/4/p/0"), 404u);  // outside the grid
  EXPECT_EQ(status("/api/datasets/ds/tiles/0/nope/0"), 404u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/0/p/3"), 404u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/0/p/0?time=1"), 404u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/0/p/0?time=%zz"), 404u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/0/p"), 404u);
  EXPECT_EQ(status("/api/datasets/nope"), 404u);
  EXPECT_EQ(status("/api/nope"), 404u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/0/p/0?time=0&format=stored"), 200u);
  EXPECT_EQ(status("/api/datasets/ds/tiles/0/%70/0"), 200u);  // %70 = p
  Reply e = get("/api/datasets/ds/tiles/abc/p/0");
  const auto j = nlohmann::json::parse(body_of(e.res));
  EXPECT_EQ(j["error"], "Bad Request");
  EXPECT_NE(j["detail"].get<std::string>().find("region"), std::string::npos);
  // A name that is not UTF-8 still gives a JSON document (the bad bytes replaced).
  Reply odd = get("/api/datasets/%ff%fe");
  EXPECT_EQ(odd.res.result_int(), 404u);
  const auto k = nlohmann::json::parse(body_of(odd.res));
  EXPECT_EQ(k["error"], "Not Found");
  EXPECT_NE(k["detail"].get<std::string>().find("\xEF\xBF\xBD"), std::string::npos) << k["detail"];
}

// Several times: ?time=NAME picks the time by its manifest name, no time means the first, a
// name the dataset lacks is a 404 listing the times; ETags are the frames' hashes, so they
// differ between times wherever the bytes do (the flags tiles are the same at every time).
TEST(HandlerTimes, TimeNamesNoTimeBadTimeAndEtags) {
  test::TempDir dir("handler-times");
  const std::vector<std::string> times{"0", "0.5", "1e-05x"};
  // The fixture refuses nothing, but the manifest reader does: times must be numbers.
  const auto bad = test::write_fixture_dataset(dir.path() / "bad", 3, 0, times);
  std::string error;
  EXPECT_FALSE(Catalog::load({DatasetSpec{"bad", dir.path() / "bad"}}, error));
  EXPECT_NE(error.find("times[2]: \"1e-05x\" is not a time folder name"), std::string::npos) << error;

  const auto data = test::write_fixture_dataset(dir.path() / "ds", 3, 0, {"0", "0.5", "2", "1e+01"});
  auto catalog = Catalog::load({DatasetSpec{"ds", dir.path() / "ds"}}, error);
  ASSERT_TRUE(catalog) << error;
  TileCache cache(1 << 20);
  Metrics metrics;
  const Context ctx{*catalog, cache, metrics, nullptr};
  auto get = [&](const std::string& target, std::initializer_list<std::pair<std::string, std::string>> headers = {}) {
    Request req;
    req.method(http::verb::get);
    req.target(target);
    req.version(11);
    req.set(http::field::host, "localhost");
    for (const auto& [k, v] : headers) req.set(k, v);
    return handle(req, ctx);
  };
  const std::string url = "/api/datasets/ds/tiles/3/p/2";
  std::set<std::string> etags;
  const std::vector<std::pair<std::string, uint32_t>> names{{"", 0}, {"?time=0", 0}, {"?time=0.5", 1},
                                                            {"?time=2", 2}, {"?time=1e%2B01", 3}, {"?time=1e+01", 3}};
  for (const auto& [query, t] : names) {
    SCOPED_TRACE(query);
    const Reply r = get(url + query);
    ASSERT_EQ(r.res.result_int(), 200u) << body_of(r.res);
    const auto& tile = data.tiles.at(TileKey{t, 3, 0, 2});
    EXPECT_EQ(body_of(r.res), std::string(tile.stored.begin(), tile.stored.end()));
    EXPECT_EQ(r.res[http::field::etag], quoted_etag(tile.entry.hash));
    EXPECT_EQ(r.res[http::field::cache_control], "public, max-age=31536000, immutable");
    EXPECT_EQ(r.res["X-Tile-Time"], catalog->datasets()[0]->manifest.times[t]);
    etags.insert(std::string(r.res[http::field::etag]));
    // A validator of another time does not match.
    const auto& other = data.tiles.at(TileKey{(t + 1) % 4, 3, 0, 2});
    EXPECT_EQ(get(url + query, {{"If-None-Match", quoted_etag(other.entry.hash)}}).res.result_int(), 200u);
    EXPECT_EQ(get(url + query, {{"If-None-Match", quoted_etag(tile.entry.hash)}}).res.result_int(), 304u);
    const Reply raw = get(url + query + (query.empty() ? "?" : "&") + "format=raw");
    ASSERT_EQ(raw.res.result_int(), 200u);
    std::vector<float> got(raw.res.body().size / 4);
    std::memcpy(got.data(), body_of(raw.res).data(), got.size() * 4);
    EXPECT_EQ(got, tile.values);
  }
  EXPECT_EQ(etags.size(), 4u) << "one ETag per time";
  EXPECT_EQ(get("/api/datasets/ds/tiles/3/_flags/2?time=0").res[http::field::etag],
            get("/api/datasets/ds/tiles/3/_flags/2?time=2").res[http::field::etag])
      << "identical frames, identical strong validator";

  for (const std::string bad_time : {"5", "0.50", "1", "", "1e%2B1", "%zz"}) {
    SCOPED_TRACE(bad_time);
    const Reply r = get(url + "?time=" + bad_time);
    EXPECT_EQ(r.res.result_int(), 404u);
    EXPECT_EQ(r.res[http::field::cache_control], "no-store");
    const auto j = nlohmann::json::parse(body_of(r.res));
    EXPECT_EQ(j["error"], "Not Found");
    EXPECT_EQ(j["times"], nlohmann::json::array({"0", "0.5", "2", "1e+01"}));
    EXPECT_NE(j["detail"].get<std::string>().find("times: 0 0.5 2 1e+01"), std::string::npos) << j["detail"];
  }
  const auto list = nlohmann::json::parse(body_of(get("/api/datasets").res));
  EXPECT_EQ(list[0]["times"], nlohmann::json::array({"0", "0.5", "2", "1e+01"}));
  EXPECT_EQ(list[0]["time"], "0");
  EXPECT_EQ(list[0]["tiles"], 4 * test::kFixtureTiles);
}

TEST_F(HandlerTest, MethodsHeadAndOptions) {
  Reply post = get("/api/datasets", {}, http::verb::post);
  EXPECT_EQ(post.res.result_int(), 405u);
  EXPECT_EQ(post.res[http::field::allow], "GET, HEAD, OPTIONS");
  EXPECT_EQ(get("/", {}, http::verb::delete_).res.result_int(), 405u);
  Reply head = get(tile_url(0, "U", 2), {}, http::verb::head);
  ASSERT_EQ(head.res.result_int(), 200u);
  EXPECT_EQ(head.res.body().size, 0u);
  EXPECT_EQ(head.res[http::field::content_length], std::to_string(data_.tiles.at(TileKey{0, 0, 1, 2}).stored.size()));
  Reply opt =
      get(tile_url(0, "U", 2), {{"Origin", "http://x"}, {"Access-Control-Request-Method", "GET"}}, http::verb::options);
  EXPECT_EQ(opt.res.result_int(), 204u);
  EXPECT_EQ(opt.res[http::field::access_control_allow_origin], "*");
  EXPECT_NE(opt.res[http::field::access_control_allow_methods].find("GET"), std::string::npos);
  EXPECT_NE(opt.res[http::field::access_control_allow_headers].find("Range"), std::string::npos);
  Reply t = get(tile_url(0, "U", 2));
  EXPECT_NE(t.res[http::field::access_control_expose_headers].find("X-Tile-Shape"), std::string::npos);
  EXPECT_NE(t.res[http::field::access_control_expose_headers].find("ETag"), std::string::npos);
}

TEST_F(HandlerTest, FramingThatCannotBeTrustedIsRefused) {
  for (auto headers : std::vector<std::vector<std::pair<std::string, std::string>>>{
           {{"Transfer-Encoding", "chunked"}},
           {{"Transfer-Encoding", "identity"}},
           {{"Content-Length", "5"}},
           {{"Content-Length", "0"}, {"Content-Length", "0"}},
           {{"Content-Length", "abc"}},
           {{"Content-Length", "4"}, {"Transfer-Encoding", "chunked"}}}) {
    Request req;
    req.method(http::verb::get);
    req.target("/healthz");
    req.version(11);
    req.set(http::field::host, "x");
    for (const auto& [k, v] : headers) req.insert(k, v);
    Reply r = handle(req, *ctx_);
    EXPECT_EQ(r.res.result_int(), 400u) << headers[0].first;
    EXPECT_TRUE(r.close);
  }
  Reply ok = get("/healthz", {{"Content-Length", "0"}});
  EXPECT_EQ(ok.res.result_int(), 200u);
  EXPECT_FALSE(ok.close);
  Request no_host;
  no_host.method(http::verb::get);
  no_host.target("/healthz");
  no_host.version(11);
  EXPECT_EQ(handle(no_host, *ctx_).res.result_int(), 400u);
  std::string long_target(5001, 'a');
  long_target[0] = '/';
  EXPECT_EQ(get(long_target).res.result_int(), 414u);
  EXPECT_TRUE(get("/healthz", {{"Connection", "close"}}).close);
}

TEST_F(HandlerTest, StaticFilesStayInTheWebRoot) {
  Reply index = get("/");
  ASSERT_EQ(index.res.result_int(), 200u);
  EXPECT_EQ(index.res[http::field::content_type], "text/html; charset=utf-8");
  EXPECT_NE(body_of(index.res).find("cfdtiles"), std::string::npos);
  EXPECT_FALSE(index.res[http::field::last_modified].empty());
  const std::string etag(index.res[http::field::etag]);
  EXPECT_EQ(get("/", {{"If-None-Match", etag}}).res.result_int(), 304u);
  Reply js = get("/app.mjs");
  ASSERT_EQ(js.res.result_int(), 200u);
  EXPECT_EQ(js.res[http::field::content_type], "text/javascript; charset=utf-8");
  EXPECT_EQ(get("/sub").res.result_int(), 301u);
  EXPECT_EQ(get("/sub").res[http::field::location], "/sub/");
  EXPECT_EQ(body_of(get("/sub/").res), "sub\n");
  for (const char* bad :
       {"/../outside.txt", "/%2e%2e/outside.txt", "/sub/%2e%2e/%2e%2e/outside.txt", "/sub%2f..%2f..%2foutside.txt",
        "//outside.txt", "/sub\\..\\..\\outside.txt", "/index.html%00.png"})
    EXPECT_EQ(get(bad).res.result_int(), 400u) << bad;
  for (const char* hidden : {"/link.txt", "/uplink/outside.txt", "/.secret", "/missing.js", "/uplink/"})
    EXPECT_EQ(get(hidden).res.result_int(), 404u) << hidden;
  EXPECT_EQ(mime_type("a.wasm"), "application/wasm");
  EXPECT_EQ(mime_type("a.JS"), "text/javascript; charset=utf-8");
  EXPECT_EQ(mime_type("a.svg"), "image/svg+xml");
  EXPECT_EQ(mime_type("a.png"), "image/png");
  EXPECT_EQ(mime_type("a.css"), "text/css; charset=utf-8");
  EXPECT_EQ(mime_type("a.json"), "application/json");
}

TEST_F(HandlerTest, HealthAndMetrics) {
  Reply h = get("/healthz");
  EXPECT_EQ(h.res.result_int(), 200u);
  EXPECT_EQ(body_of(h.res), "ok\n");
  metrics_.record(Route::tile, 200, 123, 0.002);
  get(tile_url(0, "p", 0));
  Reply m = get("/metrics");
  const std::string text = body_of(m.res);
  EXPECT_NE(text.find("cfdtiles_requests_total{route=\"tile\",status=\"200\"} 1"), std::string::npos) << text;
  EXPECT_NE(text.find("cfdtiles_cache_misses_total 1"), std::string::npos);
  EXPECT_NE(text.find("cfdtiles_request_duration_seconds_bucket{le=\"+Inf\"} 1"), std::string::npos);
  EXPECT_NE(text.find("cfdtiles_open_connections 0"), std::string::npos);
  EXPECT_NE(text.find("cfdtiles_cache_entries 1"), std::string::npos);
}

TEST_F(HandlerTest, DamagedTileIs500) {
  // Truncate the pack after loading: tiles not yet cached can no longer be read.
  std::filesystem::resize_file(dir_.path() / "ds" / "tiles.pack", 100);
  Reply r = get(tile_url(3, "T", 2));
  EXPECT_EQ(r.res.result_int(), 500u);
  EXPECT_NE(nlohmann::json::parse(body_of(r.res))["detail"].get<std::string>().find("tiles.pack"), std::string::npos);
  EXPECT_EQ(get(tile_url(3, "T", 2) + "?format=raw").res.result_int(), 500u);
}

}  // namespace
