// Predicted tiles are lossless: a build that predicts (the default) decodes to exactly the tiles
// of a build that stores every voxel, element for element, for every encoding, with and
// without shuffle and halo, on sparse, dense, empty and single-cell regions and at a 1e7 m
// offset; a version 1 dataset (no predicted tiles) is still read.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <unistd.h>

#include <fstream>

#include "cfdtiles/tiler/build_pipeline.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "cfdtiles/tile_decode.hpp"
#include "cfdtiles/tile_predict.hpp"
#include "test_cells.hpp"

namespace cfdtiles::build {
namespace {
using testing::Cell;
namespace fs = std::filesystem;

struct Case {
  std::string name;
  Box area;
  std::vector<Cell> cells;
};

// 4 x 3 x 2 regions of 10 m: random cells with two regions left empty and one holding a
// single cell (sparse at LoD 3), plus a region whose every LoD-3 voxel has one cell (dense).
Case mixed(glm::dvec3 offset) {
  const Box area{offset, offset + glm::dvec3(40, 30, 20)};
  Case c{"mixed", area, {}};
  // The same cells and values at any offset (f16 could not hold values of 1e7).
  for (auto& cell : testing::random_cells(3000, glm::dvec3(0), area.max - area.min, 7)) {
    const glm::dvec3 l = cell.c;
    cell.c += offset;
    if (l.x < 10 && l.y < 10 && l.z < 10) continue;                                 // region 0 empty
    if (l.x >= 20 && l.x < 30 && l.y >= 10 && l.y < 20 && l.z >= 10) continue;      // region 18 empty
    if (l.x >= 30 && l.y >= 20 && l.z < 10) continue;                               // region 11: one cell below
    if (l.x >= 10 && l.x < 20 && l.y < 10 && l.z < 10) continue;                    // region 1: dense below
    c.cells.push_back(std::move(cell));
  }
  c.cells.push_back(Cell{offset + glm::dvec3(33.3, 21.7, 4.2), {1.5, 2, -3, 4}});
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) {
        const glm::dvec3 p = offset + glm::dvec3(10 + (i + 0.5) * 1.25, (j + 0.5) * 1.25, (k + 0.5) * 1.25);
        c.cells.push_back(Cell{p, {i * 0.25 - j + k * 1e-3, double(i), double(j), -double(k)}});
      }
  return c;
}

// every: every value tile of LoD >= 1 predicted, dense regions' too (else the writer's choice).
BuildOptions options(const fs::path& out, Encoding e, bool shuffle, int halo, bool predict, bool every = true) {
  BuildOptions o;
  o.predict_every = every;
  o.out = out;
  o.region_size = 10;
  o.max_lod = 3;
  o.threads = 2;
  o.progress = false;
  o.memory_budget = 64ull << 20;
  o.encoding = e;
  o.shuffle = shuffle;
  o.halo = halo;
  o.predict = predict;
  return o;
}

struct Opened {
  std::optional<Manifest> manifest;
  std::optional<PackReader> pack;
};
Opened open(const fs::path& dir) {
  std::string error;
  Opened d;
  d.manifest = read_manifest_file((dir / "manifest.json").string(), error);
  EXPECT_TRUE(d.manifest) << error;
  d.pack = PackReader::open(dir, error);
  EXPECT_TRUE(d.pack) << error;
  return d;
}

// Every tile of `a` and `b` decodes to the same stored elements; returns the predicted count.
size_t expect_same_tiles(const Opened& a, const Opened& b) {
  EXPECT_EQ(a.pack->entries().size(), b.pack->entries().size());
  size_t predicted = 0;
  std::vector<uint8_t> ea, eb;
  for (size_t i = 0; i < a.pack->entries().size(); ++i) {
    const IndexEntry& x = a.pack->entries()[i];
    const IndexEntry& y = b.pack->entries()[i];
    EXPECT_EQ(x.key(), y.key());
    EXPECT_EQ(x.min, y.min);
    EXPECT_EQ(x.max, y.max);
    const int c = a.manifest->quantities.at(x.quantity).components;
    const DecodeResult rx = decode_elements(*a.pack, tile_context(*a.manifest), x, c, ea);
    const DecodeResult ry = decode_elements(*b.pack, tile_context(*b.manifest), y, c, eb);
    EXPECT_TRUE(rx.ok()) << rx.check;
    EXPECT_TRUE(ry.ok()) << ry.check;
    EXPECT_EQ(ea, eb) << "region " << x.region << " quantity " << x.quantity << " lod " << int(x.lod);
    predicted += ((x.flags | y.flags) & kEntryPredicted) ? 1 : 0;
  }
  return predicted;
}

TEST(PredictedTiles, DecodeToTheTilesOfEveryVoxelForEveryEncodingShuffleAndHalo) {
  testing::TempDir tmp;
  for (const glm::dvec3 offset : {glm::dvec3(0), glm::dvec3(1e7, -1e7, 1e7)}) {
    const Case c = mixed(offset);
    const testing::MemorySource src(testing::p_and_u(), {c.cells});
    const SourceInfo info{.path = std::string("/memory/case"), .times = {"1"}, .point_bounds = c.area};
    for (Encoding e : {Encoding::f32, Encoding::f16, Encoding::q16, Encoding::q8})
      for (bool shuffle : {false, true})
        for (int halo : {0, 1}) {
          SCOPED_TRACE(std::string(encoding_name(e)) + (shuffle ? " shuffled" : "") + " halo " +
                       std::to_string(halo) + " offset " + std::to_string(offset.x));
          const auto dense = tmp.path() / "dense", pred = tmp.path() / "pred";
          run_build(src, nullptr, info, options(dense, e, shuffle, halo, false));
          run_build(src, nullptr, info, options(pred, e, shuffle, halo, true));
          const Opened d = open(dense), p = open(pred);
          ASSERT_TRUE(d.pack && p.pack);
          for (const IndexEntry& x : d.pack->entries()) EXPECT_FALSE(x.flags & kEntryPredicted);
          // Every value tile of LoD 1..3 of the 22 non-empty regions (p and U) is predicted.
          EXPECT_EQ(expect_same_tiles(d, p), 22u * 2 * 3);
          EXPECT_LT(fs::file_size(pred / "tiles.pack"), fs::file_size(dense / "tiles.pack"));
          fs::remove_all(dense);
          fs::remove_all(pred);
        }
  }
}

// By default a tile is predicted where that pays for a client holding nothing of the region
// (tile_predict.hpp): up to kPredictMeasuredMaxLod and in sparse finer tiles by the frames'
// sizes, in the other finer tiles by the share of inferred voxels. The chosen mix decodes to the tiles of every voxel.
TEST(PredictedTiles, ByDefaultWhereThePredictedStreamWithItsChainIsSmaller) {
  testing::TempDir tmp;
  const Case c = mixed(glm::dvec3(0));
  const testing::MemorySource src(testing::p_and_u(), {c.cells});
  const SourceInfo info{.path = std::string("/memory/case"), .times = {"1"}, .point_bounds = c.area};
  const auto dense = tmp.path() / "dense", every = tmp.path() / "every", chosen = tmp.path() / "chosen";
  auto opts = [&](const fs::path& out, bool predict, bool all) {
    BuildOptions o = options(out, Encoding::f32, false, 1, predict, all);
    o.max_lod = kPredictMeasuredMaxLod + 1;
    return o;
  };
  run_build(src, nullptr, info, opts(dense, false, false));
  run_build(src, nullptr, info, opts(every, true, true));
  run_build(src, nullptr, info, opts(chosen, true, false));
  const Opened d = open(dense), e = open(every), p = open(chosen);
  ASSERT_TRUE(d.pack && e.pack && p.pack);
  auto entry = [](const Opened& o, int64_t r, uint16_t q, int lod) {
    const IndexEntry* x = o.pack->find(TileKey{0, static_cast<uint32_t>(r), q, static_cast<uint8_t>(lod)});
    EXPECT_NE(x, nullptr);
    return x;
  };
  size_t predicted = 0, stored_dense = 0, measured_predicted = 0, measured_dense = 0;
  size_t sparse_compared = 0, share_chosen = 0;
  for (const Region& r : p.manifest->regions)
    for (uint16_t q = 0; q < 2; ++q) {
      uint64_t chain = entry(p, r.id, q, 0)->stored_size;
      EXPECT_FALSE(entry(p, r.id, q, 0)->flags & kEntryPredicted);
      for (int lod = 1; lod <= kPredictMeasuredMaxLod + 1; ++lod) {
        const IndexEntry* x = entry(p, r.id, q, lod);
        const uint64_t flags = entry(p, r.id, 2, lod)->stored_size;
        const int64_t inferred = r.tiles[2].inferred[static_cast<size_t>(lod)];
        const bool compared = compare_frames(lod, inferred);
        const bool want = compared
                              ? prediction_pays(entry(e, r.id, q, lod)->stored_size, flags, chain,
                                                entry(d, r.id, q, lod)->stored_size)
                              : enough_inferred(lod, inferred);
        const bool got = (x->flags & kEntryPredicted) != 0;
        EXPECT_EQ(got, want) << "region " << r.id << " quantity " << q << " lod " << lod;
        (got ? predicted : stored_dense) += 1;
        if (lod <= kPredictMeasuredMaxLod) (got ? measured_predicted : measured_dense) += 1;
        if (lod > kPredictMeasuredMaxLod) (compared ? sparse_compared : share_chosen) += 1;
        chain = x->stored_size + (got ? flags + chain : 0);
      }
    }
  // The case has both kinds on both sides of the measured LoDs (sparse and dense regions).
  EXPECT_GT(measured_predicted, 0u);
  EXPECT_GT(measured_dense, 0u);
  EXPECT_GT(predicted - measured_predicted, 0u);
  // Finer than that, sparse tiles (the single-cell regions) compare frames, the others do not.
  EXPECT_GT(sparse_compared, 0u);
  EXPECT_GT(share_chosen, 0u);
  EXPECT_EQ(expect_same_tiles(d, p), predicted);
  EXPECT_FALSE(enough_inferred(2, 22));
  EXPECT_TRUE(enough_inferred(2, 23));
  EXPECT_TRUE(compare_frames(kPredictMeasuredMaxLod, 0));
  EXPECT_TRUE(compare_frames(5, 32768 - 256));
  EXPECT_FALSE(compare_frames(5, 32768 - 257));
}

void write_file(const fs::path& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }

void set_version(const fs::path& file, uint32_t v) {
  const int fd = ::open(file.c_str(), O_WRONLY);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::pwrite(fd, &v, 4, 8), 4);
  ::close(fd);
}

TEST(PredictedTiles, VersionOneDatasetsAreStillReadAndCannotHoldPredictedTiles) {
  testing::TempDir tmp;
  const Case c = mixed(glm::dvec3(0));
  const testing::MemorySource src(testing::p_and_u(), {c.cells});
  const SourceInfo info{.path = std::string("/memory/case"), .times = {"1"}, .point_bounds = c.area};
  const auto old = tmp.path() / "old", pred = tmp.path() / "pred";
  run_build(src, nullptr, info, options(old, Encoding::f32, false, 1, false));
  run_build(src, nullptr, info, options(pred, Encoding::f32, false, 1, true));
  // A version 1 dataset as older builds wrote it: the same entries under version 1 headers.
  set_version(old / "tiles.pack", 1);
  set_version(old / "tiles.idx", 1);
  auto j = nlohmann::json::parse(testing::read_file(old / "manifest.json"));
  j["version"] = 1;
  for (auto& q : j["quantities"]) q.erase("predicted");
  write_file(old / "manifest.json", j.dump());
  const Opened o = open(old), p = open(pred);
  ASSERT_TRUE(o.pack && p.pack);
  EXPECT_FALSE(o.manifest->quantities[0].predicted);
  EXPECT_TRUE(p.manifest->quantities[0].predicted);
  expect_same_tiles(o, p);
  // Version 1 knows no predicted flag: such an entry in a version 1 index is refused.
  set_version(pred / "tiles.pack", 1);
  set_version(pred / "tiles.idx", 1);
  std::string error;
  EXPECT_FALSE(PackReader::open(pred, error));
  EXPECT_NE(error.find("unknown flag bits 0x2"), std::string::npos) << error;
  // A version from the future is refused with a message saying so.
  set_version(pred / "tiles.pack", 3);
  set_version(pred / "tiles.idx", 3);
  EXPECT_FALSE(PackReader::open(pred, error));
  EXPECT_NE(error.find("format version 3, this build reads versions 1 to 2 (a newer cfdtiles wrote it)"),
            std::string::npos)
      << error;
}

}  // namespace
}  // namespace cfdtiles::build
