// End to end (coordinates offset by 1e7 m with 1e-3 m cells): the same small synth
// case built at the origin and at --offset 1e7,1e7,0 gives the same grid, the same regions with
// the same cell counts, byte-equal `_flags` tiles (every centre lands in the same voxel) and
// p / U tiles equal within 1e-5. The case sits on both knife edges: 0.02 / 0.008 = 2.5 and
// 0.012 / 0.008 = 1.5 regions per axis, and centres on LoD-3 voxel faces (e.g. x = 2.5 mm).
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "cfdtiles/tile_decode.hpp"
#include "run_program.hpp"
#include "test_cells.hpp"

namespace cfdtiles::build {
namespace {
namespace fs = std::filesystem;

// The p and U the synth tool writes differ at the offset by its own rounding of the centroid
// (~2e-9 m at 1e7 in a 0.02 m box: ~6e-7 in p); the tiles are float32 means of them.
constexpr double kValueTolerance = 1e-5;

// synth + build of the case moved by `offset`; returns the dataset folder.
fs::path make_dataset(const fs::path& root, const std::string& name, const std::string& offset) {
  const fs::path c = root / (name + "-case"), out = root / (name + "-ds");
  auto s = run(
      {"cfdtiles-synth", c.string(), "--quiet", "--cells", "20,20,12", "--size", "0.02,0.02,0.012", "--offset", offset},
      root);
  EXPECT_EQ(s.status, 0) << s.err;
  auto b = run({"cfdtiles-preprocess", "build", c.string(), out.string(), "--quiet", "--region-size", "0.008",
                "--max-lod", "3", "--fields", "p,U"},
               root);
  EXPECT_EQ(b.status, 0) << b.err;
  return out;
}

// The tile's values, a predicted one rebuilt from its chain (which tiles are predicted may differ
// between the two datasets: the choice follows the frames' sizes).
std::vector<float> tile_values(const PackReader& pack, const Manifest& m, const IndexEntry& e) {
  std::vector<float> values;
  const DecodeResult r = decode_values(pack, m, e, values);
  EXPECT_TRUE(r.ok()) << r.check;
  return values;
}

TEST(GridTranslationCli, OffsetOf1e7GivesTheSameGridAndTiles) {
  testing::TempDir tmp;
  const fs::path a = make_dataset(tmp.path(), "origin", "0,0,0");
  const fs::path b = make_dataset(tmp.path(), "offset", "1e7,1e7,0");
  std::string error;
  const auto ma = read_manifest_file((a / "manifest.json").string(), error);
  ASSERT_TRUE(ma) << error;
  const auto mb = read_manifest_file((b / "manifest.json").string(), error);
  ASSERT_TRUE(mb) << error;

  // Grid: same counts; sizes and translated bounds within the bounds' rounding at 1e7 (a few
  // ulps of 1e7 = 1.9e-9 m; 1e-8 m asserted).
  const glm::dvec3 shift{1e7, 1e7, 0};
  EXPECT_EQ(ma->grid.dims, (std::array<int64_t, 3>{3, 3, 2}));
  EXPECT_EQ(mb->grid.dims, ma->grid.dims);
  for (int d = 0; d < 3; ++d) {
    EXPECT_NEAR(mb->grid.size[d], ma->grid.size[d], 1e-8) << "axis " << d;
    EXPECT_NEAR(mb->grid.bounds.min[d] - shift[d], ma->grid.bounds.min[d], 1e-8) << "axis " << d;
    EXPECT_NEAR(mb->grid.bounds.max[d] - shift[d], ma->grid.bounds.max[d], 1e-8) << "axis " << d;
  }
  EXPECT_EQ(mb->empty_regions, ma->empty_regions);
  ASSERT_EQ(mb->regions.size(), ma->regions.size());
  ASSERT_EQ(mb->quantities.size(), ma->quantities.size());
  for (size_t r = 0; r < ma->regions.size(); ++r) {
    EXPECT_EQ(mb->regions[r].id, ma->regions[r].id);
    EXPECT_EQ(mb->regions[r].cells, ma->regions[r].cells) << "region " << ma->regions[r].id;
  }

  // Tiles: every key of one pack in the other; flags equal, values within kValueTolerance.
  auto pa = PackReader::open(a, error);
  ASSERT_TRUE(pa) << error;
  auto pb = PackReader::open(b, error);
  ASSERT_TRUE(pb) << error;
  ASSERT_EQ(pb->entries().size(), pa->entries().size());
  const int flags = ma->quantity_index(kFlagsQuantity);
  ASSERT_GE(flags, 0);
  double worst = 0;
  size_t compared = 0;
  for (const IndexEntry& ea : pa->entries()) {
    const IndexEntry* eb = pb->find(ea.key());
    ASSERT_NE(eb, nullptr) << "tile " << ea.region << "/" << ea.quantity << "/" << int{ea.lod} << " missing at 1e7";
    const auto va = tile_values(*pa, *ma, ea), vb = tile_values(*pb, *mb, *eb);
    ASSERT_EQ(vb.size(), va.size());
    for (size_t i = 0; i < va.size(); ++i) {
      if (ea.quantity == flags) {
        ASSERT_EQ(vb[i], va[i]) << "flags of tile " << ea.region << "/" << int{ea.lod} << " voxel " << i;
      } else {
        ASSERT_NEAR(vb[i], va[i], kValueTolerance)
            << "tile " << ea.region << "/" << ea.quantity << "/" << int{ea.lod} << " value " << i;
        worst = std::max(worst, std::fabs(static_cast<double>(vb[i]) - va[i]));
      }
      ++compared;
    }
  }
  EXPECT_EQ(pa->entries().size(), 18u * 3u * 4u);  // regions x (p, U, _flags) x LoD 0..3
  RecordProperty("max_abs_value_difference", std::to_string(worst));
  std::printf("compared %zu tile values, largest |difference| %.3g\n", compared, worst);
}

}  // namespace
}  // namespace cfdtiles::build
