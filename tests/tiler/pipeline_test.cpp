// The whole pipeline on cells held in memory: output independent of threads, of the split
// into pieces (decomposed == reconstructed) and of the pyramids kept between passes, pack + manifest round-trip through
// PackReader/parse_manifest, LoD-0 values and halos against the cells, lossy encodings.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <set>

#include "cfdtiles/tiler/build_pipeline.hpp"
#include "cfdtiles/tiler/lod_builder.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "cfdtiles/tile_decode.hpp"
#include "test_cells.hpp"

namespace cfdtiles::build {
namespace {
using testing::Cell;
namespace fs = std::filesystem;

const Box kArea{{0, 0, 0}, {40, 30, 20}};

// Cells over the area except two holes, so that some regions are empty (m = 10: 4 x 3 x 2).
std::vector<Cell> area_cells(size_t n) {
  auto all = testing::random_cells(n, kArea.min, kArea.max, 42);
  std::vector<Cell> out;
  for (auto& c : all) {
    if (c.c.x < 10 && c.c.y < 10 && c.c.z < 10) continue;                                 // region 0 empty
    if (c.c.x >= 20 && c.c.x < 30 && c.c.y >= 10 && c.c.y < 20 && c.c.z >= 10) continue;  // region 18 empty
    out.push_back(std::move(c));
  }
  return out;
}

SourceInfo info_for(const Box& b) {
  // Designated initialisers: gcc 12 warns falsely (-Wrestrict) on assigning short literals.
  return SourceInfo{
      .path = std::string("/memory/case"), .times = {"1"}, .input_bytes = 1000000, .point_bounds = b};
}

BuildOptions options(const fs::path& out, int threads) {
  BuildOptions o;
  o.out = out;
  o.region_size = 10;
  o.max_lod = 3;
  o.threads = threads;
  o.progress = false;
  o.memory_budget = 64ull << 20;
  return o;
}

std::string manifest_without_build(const fs::path& dir) {
  auto j = nlohmann::json::parse(testing::read_file(dir / "manifest.json"));
  j.erase("build");
  return j.dump(1);
}

std::vector<std::vector<Cell>> split(std::vector<Cell> cells, size_t pieces, unsigned seed) {
  std::mt19937 rng(seed);
  std::shuffle(cells.begin(), cells.end(), rng);
  std::vector<std::vector<Cell>> out(pieces);
  for (size_t i = 0; i < cells.size(); ++i) out[i % pieces].push_back(std::move(cells[i]));
  return out;
}

TEST(Pipeline, OutputIsIdenticalForAnyThreadCountPieceSplitAndPyramidCache) {
  testing::TempDir tmp;
  const auto cells = area_cells(6000);
  const testing::MemorySource one_src(testing::p_and_u(), {cells});
  const testing::MemorySource three(testing::p_and_u(), split(cells, 3, 9));
  const auto info = info_for(kArea);
  std::vector<fs::path> outs;
  for (int t : {1, 2, 4}) {
    outs.push_back(tmp.path() / std::string("t").append(std::to_string(t)));
    const BuildResult r = run_build(one_src, nullptr, info, options(outs.back(), t));
    EXPECT_FALSE(r.cancelled);
    EXPECT_EQ(r.regions, 24);
    EXPECT_EQ(r.regions_nonempty, 22);
  }
  outs.push_back(tmp.path() / "pieces");
  run_build(three, nullptr, info, options(outs.back(), 2));
  // The tile pass rebuilding every pyramid, and reusing only some of the halo pass' ones (a
  // cap of about two partitions of 3 regions), gives the same bytes as reusing them all.
  for (uint64_t cap : {uint64_t{0}, 7 * pyramid_bytes(3, 4)}) {
    outs.push_back(tmp.path() / std::string("cache").append(std::to_string(cap)));
    BuildOptions o = options(outs.back(), 2);
    o.pyramid_cache_bytes = cap;
    run_build(one_src, nullptr, info, o);
  }
  for (size_t i = 1; i < outs.size(); ++i) {
    SCOPED_TRACE(outs[i].string());
    EXPECT_EQ(testing::read_file(outs[0] / "tiles.pack"), testing::read_file(outs[i] / "tiles.pack"));
    EXPECT_EQ(testing::read_file(outs[0] / "tiles.idx"), testing::read_file(outs[i] / "tiles.idx"));
    EXPECT_EQ(manifest_without_build(outs[0]), manifest_without_build(outs[i]));
  }
  EXPECT_EQ(testing::count_prefixed(tmp.path(), "t1.tmp"), 0);
}

TEST(Pipeline, PackAndManifestRoundTripAndMatchTheCells) {
  testing::TempDir tmp;
  const auto cells = area_cells(5000);
  const testing::MemorySource src(testing::p_and_u(), split(cells, 2, 3));
  const fs::path out = tmp.path() / "ds";
  const BuildResult r = run_build(src, nullptr, info_for(kArea), options(out, 2));
  EXPECT_EQ(r.cells_binned, static_cast<int64_t>(cells.size()));

  std::string error;
  auto m = read_manifest_file((out / "manifest.json").string(), error);
  ASSERT_TRUE(m) << error;
  auto pack = PackReader::open(out, error);
  ASSERT_TRUE(pack) << error;
  ASSERT_EQ(m->quantities.size(), 3u);
  EXPECT_EQ(m->quantities[2].name, "_flags");
  EXPECT_EQ(m->quantities[0].units, "m^2 s^-2");
  EXPECT_EQ(m->regions.size(), 22u);
  EXPECT_EQ(m->empty_regions, (std::vector<int64_t>{0, 18}));
  EXPECT_EQ(pack->entries().size(), 22u * 3u * 4u);
  EXPECT_EQ(m->index_entries, pack->entries().size());

  // Global min/max and per-region LoD-0 means from the cells.
  RegionGrid g = RegionGrid::make(kArea, 10);
  std::map<int64_t, std::array<long double, 5>> sums;  // p, Ux, Uy, Uz, count
  double pmin = 1e300, pmax = -1e300;
  for (const Cell& c : cells) {
    auto& s = sums[g.region_of(c.c)];
    for (size_t k = 0; k < 4; ++k) s[k] += c.v[k];
    s[4] += 1;
    pmin = std::min(pmin, c.v[0]);
    pmax = std::max(pmax, c.v[0]);
  }
  EXPECT_EQ(m->quantities[0].min[0], pmin);
  EXPECT_EQ(m->quantities[0].max[0], pmax);
  ASSERT_EQ(m->quantities[1].min.size(), 4u);

  std::vector<float> vals;
  for (const Region& reg : m->regions) {
    const auto& s = sums.at(reg.id);
    EXPECT_EQ(reg.cells, static_cast<int64_t>(s[4]));
    for (int lod = 0; lod <= 3; ++lod)
      for (uint16_t q = 0; q < 3; ++q) {
        const IndexEntry* e = pack->find(TileKey{0, uint32_t(reg.id), q, uint8_t(lod)});
        ASSERT_NE(e, nullptr);
        EXPECT_EQ(e->stored_size, reg.tiles[q].bytes[static_cast<size_t>(lod)]);
        if (e->flags & kEntryPredicted) {
          EXPECT_TRUE(lod > 0 && q < 2);  // which ones: predict_test.cpp
        }
        ASSERT_TRUE(decode_values(*pack, *m, *e, vals).ok());
        const size_t c = q == 1 ? 3 : 1;
        const int64_t N = tile_edge(lod, 1);
        ASSERT_EQ(vals.size(), static_cast<size_t>(N * N * N) * c);
        if (lod == 0 && q < 2) {
          // Centre voxel of the 3^3 tile = the region's mean; the halo holds the 26
          // neighbours' means (or the own mean where the neighbour is empty/outside).
          const auto idx = g.index(reg.id);
          for (int64_t k = 0; k < 3; ++k)
            for (int64_t j = 0; j < 3; ++j)
              for (int64_t i = 0; i < 3; ++i) {
                const int64_t x = idx[0] + i - 1, y = idx[1] + j - 1, z = idx[2] + k - 1;
                int64_t from = reg.id;
                if (x >= 0 && y >= 0 && z >= 0 && x < g.dims[0] && y < g.dims[1] && z < g.dims[2] &&
                    sums.count(g.id(x, y, z)))
                  from = g.id(x, y, z);
                const auto& ss = sums.at(from);
                for (size_t comp = 0; comp < c; ++comp)
                  EXPECT_FLOAT_EQ(vals[static_cast<size_t>(i + 3 * (j + 3 * k)) * c + comp],
                                  static_cast<float>(ss[q == 0 ? 0 : 1 + comp] / ss[4]));
              }
        }
        if (q == 2 && lod == 0) {
          EXPECT_EQ(vals[13], 0.0f);  // centre: measured
          EXPECT_EQ(reg.tiles[2].inferred[0], 0);
        }
      }
  }
}

TEST(Pipeline, LossyEncodingsStayWithinTheirStep) {
  testing::TempDir tmp;
  const testing::MemorySource src(testing::p_and_u(), {area_cells(3000)});
  const auto info = info_for(kArea);
  auto exact_opt = options(tmp.path() / "f32", 1);
  run_build(src, nullptr, info, exact_opt);
  std::string error;
  auto exact = PackReader::open(tmp.path() / "f32", error);
  ASSERT_TRUE(exact) << error;
  const auto me = read_manifest_file((tmp.path() / "f32" / "manifest.json").string(), error);
  ASSERT_TRUE(me) << error;
  for (Encoding e : {Encoding::f16, Encoding::q16, Encoding::q8}) {
    auto o = options(tmp.path() / std::string(encoding_name(e)), 2);
    o.encoding = e;
    o.shuffle = e != Encoding::q8;
    run_build(src, nullptr, info, o);
    auto lossy = PackReader::open(o.out, error);
    ASSERT_TRUE(lossy) << error;
    const auto ml = read_manifest_file((o.out / "manifest.json").string(), error);
    ASSERT_TRUE(ml) << error;
    ASSERT_EQ(lossy->entries().size(), exact->entries().size());
    std::vector<float> a, b;
    for (size_t i = 0; i < exact->entries().size(); ++i) {
      const IndexEntry& ea = exact->entries()[i];
      const IndexEntry& eb = lossy->entries()[i];
      ASSERT_EQ(ea.key(), eb.key());
      if (ea.quantity == 2) {
        EXPECT_EQ(eb.encoding, uint8_t(Encoding::u8));
        continue;
      }
      EXPECT_EQ(eb.encoding, uint8_t(e));
      EXPECT_EQ((eb.flags & kEntryShuffled) != 0, o.shuffle);
      ASSERT_TRUE(decode_values(*exact, *me, ea, a).ok());
      ASSERT_TRUE(decode_values(*lossy, *ml, eb, b).ok());
      ASSERT_EQ(a.size(), b.size());
      const double range = ea.max - ea.min;
      const double step = e == Encoding::q8 ? range / 255 : e == Encoding::q16 ? range / 65535 : 0;
      for (size_t k = 0; k < a.size(); ++k) {
        const double tol = e == Encoding::f16 ? std::fabs(a[k]) / 1024 + 1e-7 : step / 2 * 1.0001 + 1e-6;
        ASSERT_NEAR(b[k], a[k], tol) << encoding_name(e) << " entry " << i;
      }
    }
  }
}

}  // namespace
}  // namespace cfdtiles::build
