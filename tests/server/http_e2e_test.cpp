// End to end: cfdtiles-synth → cfdtiles-preprocess build → cfdtiles-serve, and every tile
// the server sends equals the preprocessor's pack bytes (and decodes the same way raw).
// Skipped when the synth and preprocess binaries are not built in the same build tree.
#include <gtest/gtest.h>
#include <signal.h>

#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "cfdtiles/tile_decode.hpp"
#include "http_client.hpp"
#include "server_process.hpp"
#include "subprocess.hpp"
#include "temp_dir.hpp"

namespace {

using namespace cfdtiles;
using namespace cfdtiles::test;
namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

TEST(EndToEnd, PreprocessedCaseServedByteForByte) {
  const fs::path bin = CFDTILES_BIN_DIR;
  if (!fs::exists(bin / "cfdtiles-synth") || !fs::exists(bin / "cfdtiles-preprocess"))
    GTEST_SKIP() << "cfdtiles-synth / cfdtiles-preprocess not built in " << bin;
  TempDir tmp("server-e2e");
  const fs::path caze = tmp.path() / "case", ds = tmp.path() / "city";
  const std::string synth =
      (bin / "cfdtiles-synth").string() + " " + caze.string() + " --cells 20,16,10 --buildings 2 -q > /dev/null";
  ASSERT_EQ(cfdtiles::testing::run_shell(synth).status, 0) << synth;
  const std::string build = (bin / "cfdtiles-preprocess").string() + " build " + caze.string() + " " + ds.string() +
                            " --region-size 50 --max-lod 3 --encoding q16 --quiet > /dev/null";
  ASSERT_EQ(cfdtiles::testing::run_shell(build).status, 0) << build;

  std::string error;
  auto manifest = read_manifest_file((ds / "manifest.json").string(), error);
  ASSERT_TRUE(manifest) << error;
  auto pack = PackReader::open(ds, error);
  ASSERT_TRUE(pack) << error;

  ServerProcess server({"--data", ds.string(), "--threads", "2"});
  auto m = http_get(server.port(), "/api/datasets/city");
  ASSERT_TRUE(m);
  EXPECT_EQ(m->body, slurp(ds / "manifest.json"));
  if (fs::exists(ds / "geometry.glb")) {
    auto g = http_get(server.port(), "/api/datasets/city/geometry");
    ASSERT_TRUE(g);
    EXPECT_EQ(g->body, slurp(ds / "geometry.glb"));
  }
  Connection c(server.port());
  for (const IndexEntry& e : pack->entries()) {
    const Quantity& q = manifest->quantities.at(e.quantity);
    const std::string url =
        "/api/datasets/city/tiles/" + std::to_string(e.region) + "/" + q.name + "/" + std::to_string(e.lod);
    std::vector<uint8_t> frame;
    ASSERT_EQ(pack->read(e, frame), std::errc{});
    ASSERT_TRUE(c.send("GET " + url + " HTTP/1.1\r\nHost: x\r\n\r\n"));
    auto stored = c.read_response();
    ASSERT_TRUE(stored);
    ASSERT_EQ(stored->status, 200) << url;
    ASSERT_EQ(stored->body, std::string(frame.begin(), frame.end())) << url;
    ASSERT_TRUE(c.send("GET " + url + "?format=raw HTTP/1.1\r\nHost: x\r\n\r\n"));
    auto raw = c.read_response();
    ASSERT_TRUE(raw);
    ASSERT_EQ(raw->status, 200) << url;
    const auto enc = static_cast<Encoding>(e.encoding);
    if (enc == Encoding::u8) {
      std::vector<uint8_t> bytes;
      ASSERT_EQ(zstd_decompress(frame, e.raw_size, bytes), std::errc{});
      if (e.flags & kEntryShuffled) unshuffle(bytes, 1);
      EXPECT_EQ(raw->body, std::string(bytes.begin(), bytes.end())) << url;
    } else {
      std::vector<float> values;
      ASSERT_TRUE(decode_values(*pack, *manifest, e, values).ok());
      ASSERT_EQ(raw->body.size(), values.size() * 4) << url;
      EXPECT_EQ(std::memcmp(raw->body.data(), values.data(), raw->body.size()), 0) << url;
    }
  }
  EXPECT_EQ(server.stop(SIGTERM), 0);
}

}  // namespace
