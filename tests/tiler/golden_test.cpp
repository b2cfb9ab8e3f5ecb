// Golden tiles: a two-region case small enough to work out by hand (the reasoning is in
// golden/README.md); the dump text of region 0, LoD 1 must match the committed files.
#include <gtest/gtest.h>

#include "cfdtiles/tiler/build_pipeline.hpp"
#include "cfdtiles/tiler/tile_text.hpp"
#include "test_cells.hpp"

namespace cfdtiles::build {
namespace {
using testing::Cell;

TEST(Golden, TwoRegionsLod1WithHalo) {
  testing::TempDir tmp;
  // Study area [0,2] x [0,1] x [0,1], m = 1: regions 0 = [0,1]^3 and 1 = [1,2] x [0,1]^2.
  const std::vector<Cell> cells{
      {{0.25, 0.25, 0.25}, {1}}, {{0.75, 0.25, 0.25}, {2}},  {{0.70, 0.30, 0.20}, {4}},
      {{0.25, 0.75, 0.75}, {8}}, {{1.25, 0.25, 0.25}, {10}}, {{1.75, 0.75, 0.75}, {20}},
  };
  const testing::MemorySource src({QuantitySpec{"p", 1, {0, 2, -2, 0, 0, 0, 0}, "m^2 s^-2"}}, {cells});
  const SourceInfo info{
      .path = std::string("/memory/golden"), .times = {"1"}, .point_bounds = Box{{0, 0, 0}, {2, 1, 1}}};
  BuildOptions o;
  o.out = tmp.path() / "ds";
  o.region_size = 1;
  o.max_lod = 1;
  o.threads = 1;
  o.progress = false;
  o.memory_budget = 32ull << 20;
  run_build(src, nullptr, info, o);
  const std::string dir = std::string(CFDTILES_SOURCE_DIR) + "/tests/tiler/golden/";
  std::string text, error;
  ASSERT_TRUE(dump_tile(o.out, 0, "p", 1, text, error)) << error;
  EXPECT_EQ(text, testing::read_file(dir + "two_regions_p_lod1.txt"));
  ASSERT_TRUE(dump_tile(o.out, 0, "_flags", 1, text, error)) << error;
  EXPECT_EQ(text, testing::read_file(dir + "two_regions_flags_lod1.txt"));
  // LoD 0: region 0's mean (1+2+4+8)/4 = 3.75 in the centre, region 1's mean 15 at +x.
  ASSERT_TRUE(dump_tile(o.out, 0, "p", 0, text, error)) << error;
  EXPECT_NE(text.find("\n3.75 3.75 15\n"), std::string::npos) << text;
  EXPECT_FALSE(dump_tile(o.out, 5, "p", 0, text, error));
  EXPECT_NE(error.find("out of range"), std::string::npos) << error;
  EXPECT_FALSE(dump_tile(o.out, 0, "T", 0, text, error));
  EXPECT_NE(error.find("quantities: p _flags"), std::string::npos) << error;
}

}  // namespace
}  // namespace cfdtiles::build
