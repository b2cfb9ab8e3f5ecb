// The LoD pyramid of one region against a brute-force reference written here: every voxel's
// mean from the cells whose centre lies in it (voxel_of at that LoD, long double sums),
// empty voxels from the parent recursively, inferred flags, per-LoD min/max.
#include "cfdtiles/tiler/lod_builder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "cfdtiles/grid.hpp"
#include "cfdtiles/tiler/halo.hpp"
#include "test_cells.hpp"

namespace cfdtiles::build {
namespace {
using testing::Cell;

struct RefLevel {
  std::vector<std::vector<double>> v;  // per voxel, 4 slots
  std::vector<bool> inferred;
};

std::vector<RefLevel> reference(const RegionGrid& g, int64_t region, int max_lod, const std::vector<Cell>& cells) {
  std::vector<RefLevel> levels;
  for (int d = 0; d <= max_lod; ++d) {
    const int64_t n = int64_t{1} << d;
    RefLevel lv;
    lv.v.assign(static_cast<size_t>(n * n * n), std::vector<double>(4, 0.0));
    lv.inferred.assign(static_cast<size_t>(n * n * n), true);
    std::vector<std::vector<long double>> sum(lv.v.size(), std::vector<long double>(4, 0));
    std::vector<int> count(lv.v.size(), 0);
    for (const Cell& c : cells) {
      if (g.region_of(c.c) != region) continue;
      auto vx = voxel_of(g, region, d, c.c);
      const auto i = static_cast<size_t>(vx[0] + n * (vx[1] + n * vx[2]));
      for (int s = 0; s < 4; ++s) sum[i][static_cast<size_t>(s)] += c.v[static_cast<size_t>(s)];
      ++count[i];
    }
    for (size_t i = 0; i < lv.v.size(); ++i) {
      if (count[i] > 0) {
        lv.inferred[i] = false;
        for (size_t s = 0; s < 4; ++s) lv.v[i][s] = static_cast<double>(sum[i][s] / count[i]);
      } else {
        EXPECT_GT(d, 0) << "LoD 0 of a region with cells must have cells";
        const int64_t x = static_cast<int64_t>(i) % n, y = (static_cast<int64_t>(i) / n) % n,
                      z = static_cast<int64_t>(i) / (n * n);
        const int64_t h = n / 2;
        const auto p = static_cast<size_t>(x / 2 + h * (y / 2 + h * (z / 2)));
        lv.v[i] = levels.back().v[p];  // the parent's final value (already filled)
      }
    }
    levels.push_back(std::move(lv));
  }
  return levels;
}

RegionPyramid build(const RegionGrid& g, int64_t region, int max_lod, const std::vector<Cell>& cells) {
  RegionAccumulator acc(max_lod, 4);
  for (const Cell& c : cells) {
    if (g.region_of(c.c) != region) continue;
    const auto vx = voxel_of(g, region, max_lod, c.c);
    acc.add({static_cast<uint16_t>(vx[0]), static_cast<uint16_t>(vx[1]), static_cast<uint16_t>(vx[2])}, c.v.data());
  }
  return build_pyramid(std::move(acc), ValueLayout({1, 3}));
}

void expect_matches(const RegionPyramid& pyr, const std::vector<RefLevel>& ref) {
  ASSERT_EQ(pyr.levels.size(), ref.size());
  for (size_t d = 0; d < ref.size(); ++d) {
    const LodLevel& lv = pyr.levels[d];
    int64_t inferred = 0;
    double pmin = 1e300, pmax = -1e300, mmin = 1e300, mmax = -1e300;
    for (size_t i = 0; i < ref[d].v.size(); ++i) {
      const auto& r = ref[d].v[i];
      ASSERT_EQ((lv.flags[i] & kFlagInferred) != 0, ref[d].inferred[i]) << "lod " << d << " voxel " << i;
      inferred += ref[d].inferred[i];
      EXPECT_FLOAT_EQ(lv.values[0][i], static_cast<float>(r[0])) << "p, lod " << d << " voxel " << i;
      for (size_t k = 0; k < 3; ++k)
        EXPECT_FLOAT_EQ(lv.values[1][i * 3 + k], static_cast<float>(r[1 + k])) << "U" << k << " lod " << d;
      pmin = std::min(pmin, r[0]);
      pmax = std::max(pmax, r[0]);
      const double mag = std::sqrt(r[1] * r[1] + r[2] * r[2] + r[3] * r[3]);
      mmin = std::min(mmin, mag);
      mmax = std::max(mmax, mag);
    }
    EXPECT_EQ(lv.inferred, inferred);
    EXPECT_NEAR(lv.min[0][0], pmin, 1e-6 * (1 + std::fabs(pmin)));
    EXPECT_NEAR(lv.max[0][0], pmax, 1e-6 * (1 + std::fabs(pmax)));
    ASSERT_EQ(lv.min[1].size(), 4u);
    EXPECT_NEAR(lv.min[1][3], mmin, 1e-5 * (1 + mmin));
    EXPECT_NEAR(lv.max[1][3], mmax, 1e-5 * (1 + mmax));
  }
}

TEST(LodBuilder, SparseCellsMatchBruteForceWithParentFallback) {
  // 60 cells in a region of 8^3 = 512 finest voxels: most voxels are inferred, several
  // levels deep; some voxels hold several cells.
  const RegionGrid g = RegionGrid::make(Box{{0, 0, 0}, {10, 10, 10}}, 10);
  auto cells = testing::random_cells(60, {0, 0, 0}, {10, 10, 10}, 7);
  // A cluster in one corner so that voxels hold several cells.
  for (int i = 0; i < 20; ++i) cells.push_back(Cell{{0.3 + 0.01 * i, 0.2, 0.4}, {double(i), 1.0 * i, -2.0, 0.5}});
  const RegionPyramid pyr = build(g, 0, 3, cells);
  EXPECT_EQ(pyr.cells, 80);
  EXPECT_EQ(pyr.levels[0].inferred, 0);
  EXPECT_GT(pyr.levels[3].inferred, 400);
  expect_matches(pyr, reference(g, 0, 3, cells));
}

TEST(LodBuilder, DenseCellsInOneRegionOfMany) {
  const RegionGrid g = RegionGrid::make(Box{{-5, 0, 100}, {15, 10, 110}}, 5);  // 4 x 2 x 2
  ASSERT_EQ(g.count(), 16);
  const auto cells = testing::random_cells(3000, {-5, 0, 100}, {15, 10, 110}, 3);
  for (int64_t r : {0, 5, 15}) expect_matches(build(g, r, 2, cells), reference(g, r, 2, cells));
}

TEST(LodBuilder, MeanDoesNotDependOnCellOrder) {
  // Values of very different magnitude: plain double sums would differ between orders.
  const RegionGrid g = RegionGrid::make(Box{{0, 0, 0}, {1, 1, 1}}, 1);
  std::vector<Cell> cells;
  for (int i = 0; i < 200; ++i)
    cells.push_back(Cell{{0.1, 0.1, 0.1}, {(i % 2 ? 1e8 : 1e-3) * (1 + i), 0.1 * i, 1.0 / (1 + i), 1e16 - i}});
  auto a = build(g, 0, 0, cells);
  std::reverse(cells.begin(), cells.end());
  auto b = build(g, 0, 0, cells);
  std::mt19937 rng(5);
  std::shuffle(cells.begin(), cells.end(), rng);
  auto c = build(g, 0, 0, cells);
  for (size_t q = 0; q < 2; ++q) {
    EXPECT_EQ(a.levels[0].values[q], b.levels[0].values[q]);
    EXPECT_EQ(a.levels[0].values[q], c.levels[0].values[q]);
  }
}

TEST(LodBuilder, RefusesEmptyRegionAndLayoutMismatch) {
  RegionAccumulator empty(2, 4);
  EXPECT_THROW(build_pyramid(std::move(empty), ValueLayout({1, 3})), std::invalid_argument);
  RegionAccumulator acc(1, 4);
  const double v[4] = {1, 2, 3, 4};
  acc.add({0, 0, 0}, v);
  EXPECT_THROW(build_pyramid(std::move(acc), ValueLayout({1})), std::invalid_argument);
}

// The halo pass's shell-only pyramid: the same parts, bit for bit, as the whole pyramid's,
// with one scratch pyramid kept across regions of different sizes and densities (the inner
// voxels it leaves from earlier regions are never read).
TEST(LodBuilder, ShellGivesTheWholePyramidsParts) {
  const RegionGrid g = RegionGrid::make(Box{{0, 0, 0}, {40, 20, 20}}, 10);  // 4 x 2 x 2
  auto cells = testing::random_cells(4000, {0, 0, 0}, {40, 20, 20}, 11);
  const auto sparse = testing::random_cells(30, {0, 0, 0}, {40, 20, 20}, 12);
  cells.insert(cells.end(), sparse.begin(), sparse.end());
  const ValueLayout layout({1, 3});
  auto accumulate = [&](int64_t region, int max_lod, const std::vector<Cell>& from) {
    RegionAccumulator acc(max_lod, 4);
    for (const Cell& c : from) {
      if (g.region_of(c.c) != region) continue;
      const auto vx = voxel_of(g, region, max_lod, c.c);
      acc.add({static_cast<uint16_t>(vx[0]), static_cast<uint16_t>(vx[1]), static_cast<uint16_t>(vx[2])}, c.v.data());
    }
    return acc;
  };
  RegionPyramid shell;
  int compared = 0;
  for (int max_lod : {4, 2, 0, 3})
    for (const std::vector<Cell>* from : {&sparse, static_cast<const std::vector<Cell>*>(&cells)})
      for (int64_t r = 0; r < g.count(); ++r) {
        RegionAccumulator a = accumulate(r, max_lod, *from);
        RegionAccumulator b = accumulate(r, max_lod, *from);
        if (a.cells() == 0) continue;
        const RegionPyramid whole = build_pyramid(std::move(a), layout);
        build_shell(std::move(b), layout, shell);
        EXPECT_EQ(b.cells(), 0);  // consumed, ready for the next region
        ASSERT_EQ(shell.levels.size(), whole.levels.size());
        EXPECT_EQ(extract_parts(shell, layout), extract_parts(whole, layout))
            << "region " << r << ", LoD 0-" << max_lod << ", " << from->size() << " cells";
        ++compared;
      }
  EXPECT_GT(compared, 20);
  RegionAccumulator empty(2, 4);
  EXPECT_THROW(build_shell(std::move(empty), layout, shell), std::invalid_argument);
}

}  // namespace
}  // namespace cfdtiles::build
