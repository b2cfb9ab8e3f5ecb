// Time series end to end on a real transient result: a 3D lid-driven cavity run by Debian's
// icoFoam in the test (skipped when OpenFOAM is not installed). Every time's tiles equal the
// reference computed from OpenFOAM's own cell centres (writeCellCentres) and that time's
// fields, voxel for voxel; the server serves each time by name; --append after icoFoam wrote
// more times adds only those; a decomposed case with its times gives the same dataset;
// bad input is refused naming the time, the field or the folder; a dataset written before
// time series (no time_ranges) is still served and can be extended.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <nlohmann/json.hpp>
#include <set>

#include "cavity_case.hpp"
#include "cfdtiles/codec.hpp"
#include "cfdtiles/foam/case.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "cfdtiles/tile_decode.hpp"
#include "http_client.hpp"
#include "run_program.hpp"
#include "server_process.hpp"
#include "tile_reference.hpp"

namespace cfdtiles::build {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// Regions of 0.05 m (2 x 2 x 2), LoD 0-3: at LoD 3 the 0.00625 m voxels are finer than the
// 0.01 m cells, so some are empty and inferred; cell centres lie mid-voxel at every LoD.
const std::vector<std::string> kShape{"--region-size", "0.05", "--max-lod", "3"};

// Made once per process: the case run to 0.03 s, OpenFOAM's centres of its mesh.
struct Cavity {
  fs::path dir;
  std::vector<glm::dvec3> centres;
  std::string error;
};

const Cavity& cavity() {
  static testing::TempDir tmp;
  static const Cavity c = [] {
    Cavity out;
    out.dir = tmp.path() / "cavity";
    out.error = testing::run_cavity(out.dir, "0.03");
    if (out.error.empty()) out.centres = testing::openfoam_centres(out.dir, tmp.path(), out.error);
    return out;
  }();
  return c;
}

#define REQUIRE_CAVITY()                                                                        \
  if (!testing::have_openfoam()) GTEST_SKIP() << "Debian's OpenFOAM (icoFoam, blockMesh) is not installed"; \
  ASSERT_EQ(cavity().error, "");                                                                \
  ASSERT_EQ(cavity().centres.size(), 1000u)

class Transient : public ::testing::Test {
 protected:
  // A private copy of the cavity (tests change theirs).
  fs::path copy_case(const std::string& name) {
    const fs::path dir = tmp.path() / name;
    fs::copy(cavity().dir, dir, fs::copy_options::recursive);
    return dir;
  }
  Outcome build(const fs::path& c, const fs::path& out, std::vector<std::string> extra) {
    std::vector<std::string> args{"cfdtiles-preprocess", "build", c.string(), out.string(), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run(args, tmp.path());
  }
  testing::TempDir tmp;
};

Manifest manifest_of(const fs::path& dir) {
  std::string error;
  auto m = read_manifest_file((dir / "manifest.json").string(), error);
  EXPECT_TRUE(m) << error;
  return m ? *m : Manifest{};
}

// Reads a field of the case (reconstructed) at `time` in cell order.
std::vector<double> field_values(const fs::path& case_dir, const std::string& time, const std::string& name) {
  const foam::Case c = foam::Case::open(case_dir);
  auto s = c.piece(0).field(time, name);
  std::vector<double> v, all;
  while (s->next(v, 4096)) all.insert(all.end(), v.begin(), v.end());
  return all;
}

// Every tile of every time of `dir` against the reference from OpenFOAM's centres and the
// fields of `case_dir`; also the per-time ranges.
void expect_tiles_match_reference(const fs::path& dir, const fs::path& case_dir) {
  const Manifest m = manifest_of(dir);
  std::string error;
  auto pack = PackReader::open(dir, error);
  ASSERT_TRUE(pack) << error;
  std::vector<int> components;
  for (const Quantity& q : m.quantities)
    if (q.kind != "flags") components.push_back(q.components);
  const auto& centres = cavity().centres;
  size_t tiles = 0;
  for (size_t t = 0; t < m.times.size(); ++t) {
    SCOPED_TRACE("time " + m.times[t]);
    std::vector<testing::ReferenceCell> cells(centres.size());
    std::vector<std::vector<double>> lo(components.size()), hi(components.size());
    for (size_t q = 0; q < components.size(); ++q) {
      const auto v = field_values(case_dir, m.times[t], m.quantities[q].name);
      const auto c = static_cast<size_t>(components[q]);
      ASSERT_EQ(v.size(), centres.size() * c);
      lo[q].assign(c == 1 ? 1 : 4, INFINITY);
      hi[q].assign(lo[q].size(), -INFINITY);
      for (size_t i = 0; i < centres.size(); ++i) {
        cells[i].centre = centres[i];
        double mag2 = 0;
        for (size_t k = 0; k < c; ++k) {
          const double x = v[i * c + k];
          cells[i].values.push_back(x);
          lo[q][k] = std::min(lo[q][k], x);
          hi[q][k] = std::max(hi[q][k], x);
          mag2 += x * x;
        }
        if (c == 3) {
          lo[q][3] = std::min(lo[q][3], std::sqrt(mag2));
          hi[q][3] = std::max(hi[q][3], std::sqrt(mag2));
        }
      }
      EXPECT_EQ(m.quantities[q].time_ranges[t].min, lo[q]) << m.quantities[q].name;
      EXPECT_EQ(m.quantities[q].time_ranges[t].max, hi[q]) << m.quantities[q].name;
    }
    const testing::TileReference ref(m.grid, m.max_lod, m.halo, components, cells);
    for (const Region& r : m.regions) {
      ASSERT_TRUE(ref.has_region(r.id));
      for (size_t q = 0; q < m.quantities.size(); ++q)
        for (int lod = 0; lod <= m.max_lod; ++lod) {
          const IndexEntry* e = pack->find(TileKey{static_cast<uint32_t>(t), static_cast<uint32_t>(r.id),
                                                   static_cast<uint16_t>(q), static_cast<uint8_t>(lod)});
          ASSERT_NE(e, nullptr) << "region " << r.id << " quantity " << q << " lod " << lod;
          std::vector<uint8_t> frame;
          std::vector<float> got;
          ASSERT_EQ(pack->read(*e, frame), std::errc());
          ASSERT_TRUE(decode_values(*pack, m, *e, got).ok());
          ++tiles;
          if (m.quantities[q].kind == "flags") {
            const auto want = ref.flags(r.id, lod);
            ASSERT_EQ(got.size(), want.size());
            for (size_t i = 0; i < got.size(); ++i)
              ASSERT_EQ(got[i], want[i]) << "flags, region " << r.id << " lod " << lod << " voxel " << i;
            continue;
          }
          const auto want = ref.values(r.id, q, lod);
          ASSERT_EQ(got.size(), want.size());
          // The builder sums in double in cell order, the reference in long double: the same
          // float but for the last bits of a rounding.
          const double scale = std::max({std::fabs(lo[q][0]), std::fabs(hi[q][0]), hi[q].back(), 1e-30});
          for (size_t i = 0; i < got.size(); ++i)
            ASSERT_NEAR(got[i], want[i], 1e-6 * scale)
                << m.quantities[q].name << ", region " << r.id << " lod " << lod << " value " << i;
        }
    }
  }
  EXPECT_EQ(tiles, pack->entries().size());
}

std::string quoted_hash(uint64_t h) {
  char hex[19];
  std::snprintf(hex, sizeof hex, "\"%016llx\"", static_cast<unsigned long long>(h));
  return hex;
}

std::string etag(const std::optional<test::HttpResponse>& r) { return r ? r->header("etag") : std::string(); }

TEST_F(Transient, EveryTimeMatchesTheReferenceAndIsServedByName) {
  REQUIRE_CAVITY();
  const fs::path out = tmp.path() / "cavity-ds";
  const Outcome b = build(cavity().dir, out, {"--times", "all", "--region-size", "0.05", "--max-lod", "3"});
  ASSERT_EQ(b.status, 0) << b.err;
  const Manifest m = manifest_of(out);
  ASSERT_EQ(m.times, (std::vector<std::string>{"0", "0.01", "0.02", "0.03"}));
  EXPECT_EQ(m.regions.size(), 8u);
  expect_tiles_match_reference(out, cavity().dir);

  // A static client finds tile (t, region at position s of "regions", quantity q, lod l) at
  // entry ((t * R + s) * Q + q) * (L + 1) + l of tiles.idx, without searching.
  {
    std::string err;
    auto idx = PackReader::open(out, err);
    ASSERT_TRUE(idx) << err;
    const size_t R = m.regions.size(), Q = m.quantities.size(), L1 = static_cast<size_t>(m.max_lod) + 1;
    ASSERT_EQ(idx->entries().size(), m.times.size() * R * Q * L1);
    for (size_t t = 0; t < m.times.size(); ++t)
      for (size_t si = 0; si < R; ++si)
        for (size_t q = 0; q < Q; ++q)
          for (size_t l = 0; l < L1; ++l) {
            const IndexEntry& e = idx->entries()[((t * R + si) * Q + q) * L1 + l];
            ASSERT_EQ(e.key(), (TileKey{static_cast<uint32_t>(t), static_cast<uint32_t>(m.regions[si].id),
                                        static_cast<uint16_t>(q), static_cast<uint8_t>(l)}));
          }
  }

  // One time built alone gives that time's tiles of the series, byte for byte.
  const fs::path one = tmp.path() / "one";
  ASSERT_EQ(build(cavity().dir, one, {"--time", "0.02", "--region-size", "0.05", "--max-lod", "3"}).status, 0);
  std::string error;
  auto all = PackReader::open(out, error), single = PackReader::open(one, error);
  ASSERT_TRUE(all && single) << error;
  for (const IndexEntry& e : single->entries()) {
    const IndexEntry* a = all->find(TileKey{2, e.region, e.quantity, e.lod});
    ASSERT_NE(a, nullptr);
    EXPECT_EQ(a->hash, e.hash);
  }

  test::ServerProcess server({"--data", "cavity=" + out.string()});
  const std::string url = "/api/datasets/cavity/tiles/3/p/2";
  std::set<std::string> etags;
  for (uint32_t t = 0; t < m.times.size(); ++t) {
    const auto r = test::http_get(server.port(), url + "?time=" + m.times[t]);
    ASSERT_TRUE(r);
    ASSERT_EQ(r->status, 200) << r->body;
    const IndexEntry* e = all->find(TileKey{t, 3, static_cast<uint16_t>(m.quantity_index("p")), 2});
    ASSERT_NE(e, nullptr);
    EXPECT_EQ(r->header("etag"), quoted_hash(e->hash));
    EXPECT_EQ(r->header("cache-control"), "public, max-age=31536000, immutable");
    EXPECT_EQ(r->header("x-tile-time"), m.times[t]);
    etags.insert(r->header("etag"));
    const auto again = test::http_get(server.port(), url + "?time=" + m.times[t],
                                      "If-None-Match: " + r->header("etag") + "\r\n");
    ASSERT_TRUE(again);
    EXPECT_EQ(again->status, 304);
  }
  // Time 0 is uniform p = 0: its tile differs from every later one, and so do those.
  EXPECT_EQ(etags.size(), m.times.size());
  EXPECT_EQ(etag(test::http_get(server.port(), url)), etag(test::http_get(server.port(), url + "?time=0")));
  const auto bad = test::http_get(server.port(), url + "?time=0.015");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 404);
  EXPECT_EQ(json::parse(bad->body)["times"], json(m.times));
  const auto list = json::parse(test::http_get(server.port(), "/api/datasets")->body);
  EXPECT_EQ(list[0]["times"], json(m.times));
}

TEST_F(Transient, AppendAddsOnlyTheTimesWrittenSince) {
  REQUIRE_CAVITY();
  const fs::path c = copy_case("growing");
  for (const char* t : {"0.03"}) fs::remove_all(c / t);  // the run so far ends at 0.02
  const fs::path out = tmp.path() / "grown";
  Outcome b = build(c, out, {"--times", "all", "--region-size", "0.05", "--max-lod", "3"});
  ASSERT_EQ(b.status, 0) << b.err;
  ASSERT_EQ(manifest_of(out).times, (std::vector<std::string>{"0", "0.01", "0.02"}));
  const std::string old_pack = testing::read_file(out / "tiles.pack");
  const std::string old_idx = testing::read_file(out / "tiles.idx");

  // Nothing new yet: up to date, nothing rewritten.
  b = build(c, out, {"--append"});
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(b.out.find("is up to date"), std::string::npos) << b.out;
  EXPECT_EQ(testing::read_file(out / "tiles.idx"), old_idx);

  // The simulation goes on to 0.04 s; --append adds 0.03 and 0.04 with the dataset's settings.
  ASSERT_EQ(testing::run_cavity(c, "0.04"), "");
  b = build(c, out, {"--append"});
  ASSERT_EQ(b.status, 0) << b.err;
  EXPECT_NE(b.out.find("2 built (0.03 .. 0.04), 3 kept from the dataset"), std::string::npos) << b.out;
  const Manifest m = manifest_of(out);
  EXPECT_EQ(m.times, (std::vector<std::string>{"0", "0.01", "0.02", "0.03", "0.04"}));
  EXPECT_EQ(testing::count_prefixed(tmp.path(), "grown.tmp"), 0);
  // The old tiles were not re-encoded: their frames are where they were, their entries as
  // they were; the new ones follow.
  const std::string pack = testing::read_file(out / "tiles.pack");
  EXPECT_EQ(pack.compare(64, old_pack.size() - 64, old_pack, 64, old_pack.size() - 64), 0);
  const std::string idx = testing::read_file(out / "tiles.idx");
  EXPECT_EQ(idx.compare(64, old_idx.size() - 64, old_idx, 64, old_idx.size() - 64), 0);
  expect_tiles_match_reference(out, c);

  // Settings of the dataset cannot be changed by an append; a time before its end is refused.
  b = build(c, out, {"--append", "--max-lod", "2"});
  EXPECT_EQ(b.status, 2);
  EXPECT_NE(b.err.find("--max-lod 2 differs from the dataset's 3"), std::string::npos) << b.err;
  fs::rename(c / "0.01", c / "0.005");
  b = build(c, out, {"--append", "--times", "0.005"});
  EXPECT_EQ(b.status, 1);
  EXPECT_NE(b.err.find("after the dataset's last time 0.04"), std::string::npos) << b.err;
  b = build(c, tmp.path() / "nothing-there", {"--append"});
  EXPECT_EQ(b.status, 1);
  EXPECT_NE(b.err.find("no dataset to extend"), std::string::npos) << b.err;
  EXPECT_EQ(testing::read_file(out / "tiles.pack"), pack);
}

TEST_F(Transient, DecomposedCaseWithItsTimesGivesTheSameDataset) {
  REQUIRE_CAVITY();
  const fs::path c = copy_case("decomposed");
  ASSERT_EQ(testing::decompose_cavity(c, 2), "");
  const fs::path whole = copy_case("whole");  // the same case without processor folders
  const fs::path a = tmp.path() / "from-whole", b = tmp.path() / "from-pieces";
  ASSERT_EQ(build(whole, a, {"--times", "all", "--region-size", "0.05", "--max-lod", "3"}).status, 0);
  const Outcome r = build(c, b, {"--times", "0.01:0.03", "--region-size", "0.05", "--max-lod", "3"});
  ASSERT_EQ(r.status, 0) << r.err;
  const Manifest m = manifest_of(b);
  EXPECT_TRUE(m.source_decomposed);
  EXPECT_EQ(m.times, (std::vector<std::string>{"0.01", "0.02", "0.03"}));
  // Entry by entry: the same frames as the reconstructed build's times 1..3.
  std::string error;
  auto pa = PackReader::open(a, error), pb = PackReader::open(b, error);
  ASSERT_TRUE(pa && pb) << error;
  ASSERT_EQ(pb->entries().size() * 4, pa->entries().size() * 3);
  for (const IndexEntry& e : pb->entries()) {
    const IndexEntry* w = pa->find(TileKey{e.time + 1, e.region, e.quantity, e.lod});
    ASSERT_NE(w, nullptr);
    EXPECT_EQ(w->hash, e.hash) << "time " << e.time << " region " << e.region << " q " << e.quantity;
  }
  // A time folder missing in one processor is named.
  fs::remove_all(c / "processor1" / "0.02");
  const Outcome gap = build(c, tmp.path() / "gap", {"--times", "all", "--region-size", "0.05", "--max-lod", "3"});
  EXPECT_EQ(gap.status, 1);
  EXPECT_NE(gap.err.find("time 0.02: no time folder " + (c / "processor1" / "0.02").string()), std::string::npos)
      << gap.err;
}

TEST_F(Transient, BadInputIsRefusedNamingTimeFieldAndFolder) {
  REQUIRE_CAVITY();
  const fs::path c = copy_case("bad");
  const fs::path out = tmp.path() / "ds";
  auto expect_refused = [&](std::vector<std::string> args, const std::string& needle, int status = 1) {
    args.insert(args.end(), kShape.begin(), kShape.end());
    const Outcome r = build(c, out, args);
    EXPECT_EQ(r.status, status) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out));
    EXPECT_EQ(testing::count_prefixed(tmp.path(), "ds.tmp"), 0);
  };
  expect_refused({"--times", "5:9"}, "--times 5:9 matches no time with fields (times: 0 0.01 0.02 0.03)");
  expect_refused({"--times", "0.01,0.7"}, "no time '0.7' (times: 0 0.01 0.02 0.03)");
  expect_refused({"--times", "2:1"}, "expected FROM:TO with FROM <= TO");
  expect_refused({"--time", "0.01", "--times", "all"}, "give one of them", 2);

  // A field missing at one time: named with the folder, or the time is skipped and reported.
  fs::remove(c / "0.02" / "U");
  expect_refused({"--times", "all"}, "time 0.02: no field U in " + (c / "0.02").string());
  Outcome r = build(c, out, {"--times", "all", "--skip-incomplete-times", "--region-size", "0.05", "--max-lod", "3"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("skipped   time 0.02 (no field U in"), std::string::npos) << r.out;
  EXPECT_EQ(manifest_of(out).times, (std::vector<std::string>{"0", "0.01", "0.03"}));
  fs::remove_all(out);
  // --fields p builds the times that have p.
  r = build(c, out, {"--times", "all", "--fields", "p", "--region-size", "0.05", "--max-lod", "3"});
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(manifest_of(out).times.size(), 4u);
  fs::remove_all(out);

  // A mesh inside a time folder (a moving or changing mesh) is refused.
  fs::copy(c / "constant" / "polyMesh", c / "0.03" / "polyMesh", fs::copy_options::recursive);
  expect_refused({"--times", "0.01,0.03", "--fields", "p"}, (c / "0.03" / "polyMesh").string() +
                                                              ": the mesh changes with time");
  // ... but not when every chosen time comes before it.
  r = build(c, out, {"--times", "0:0.02", "--fields", "p", "--region-size", "0.05", "--max-lod", "3"});
  EXPECT_EQ(r.status, 0) << r.err;
  const Outcome inspect = run({"cfdtiles-preprocess", "inspect", c.string()}, tmp.path());
  ASSERT_EQ(inspect.status, 0) << inspect.err;
  EXPECT_NE(inspect.out.find("times     4: 0 0.01 0.02 0.03"), std::string::npos) << inspect.out;
  EXPECT_NE(inspect.out.find("0.02                         p phi\n"), std::string::npos) << inspect.out;
  EXPECT_NE(inspect.out.find("(the mesh changes here"), std::string::npos) << inspect.out;
}

TEST_F(Transient, ASingleTimeDatasetWrittenBeforeTimeSeriesIsServedAndExtended) {
  REQUIRE_CAVITY();
  const fs::path c = copy_case("old");
  for (const char* t : {"0.02", "0.03"}) fs::remove_all(c / t);
  const fs::path out = tmp.path() / "old-ds";
  ASSERT_EQ(build(c, out, kShape).status, 0);  // the default: the latest time, 0.01
  // The manifest as the builder wrote it before time series: no per-time ranges, no
  // per-time build figures.
  json j = json::parse(testing::read_file(out / "manifest.json"));
  for (auto& q : j["quantities"]) q.erase("time_ranges");
  j["build"].erase("times");
  j["build"].erase("options");
  std::ofstream(out / "manifest.json") << j.dump(1) << "\n";
  {
    test::ServerProcess server({"--data", out.string()});
    const auto plain = test::http_get(server.port(), "/api/datasets/old-ds/tiles/0/U/1");
    const auto named = test::http_get(server.port(), "/api/datasets/old-ds/tiles/0/U/1?time=0.01");
    ASSERT_TRUE(plain && named);
    EXPECT_EQ(plain->status, 200);
    EXPECT_EQ(named->status, 200);
    EXPECT_EQ(plain->body, named->body);
    EXPECT_EQ(test::http_get(server.port(), "/api/datasets/old-ds/tiles/0/U/1?time=0")->status, 404);
  }
  ASSERT_EQ(testing::run_cavity(c, "0.02"), "");
  const Outcome r = build(c, out, {"--append"});
  ASSERT_EQ(r.status, 0) << r.err;
  const Manifest m = manifest_of(out);
  EXPECT_EQ(m.times, (std::vector<std::string>{"0.01", "0.02"}));
  EXPECT_EQ(m.quantities[0].time_ranges.size(), 2u);
  expect_tiles_match_reference(out, c);
}

}  // namespace
}  // namespace cfdtiles::build
