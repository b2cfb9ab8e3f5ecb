// Region grid: thesis Tables 4.1/4.2, locate() on boundaries, far from the origin and on flat
// axes, and the caps.
#include "cfdtiles/grid.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

namespace {

using cfdtiles::Box;
using cfdtiles::RegionGrid;

Box box(glm::dvec3 min, glm::dvec3 max) { return Box{min, max}; }

std::string error_of(const Box& b, double m) {
  try {
    RegionGrid::make(b, m);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

struct ThesisRow {
  double m;
  int64_t nx, ny, nz, total;
  double sx, sy, sz;
};

// Thesis Table 4.1 (counts) and Table 4.2 (sizes, printed with 2 decimals). The thesis
// truncated a few sizes instead of rounding them (7048.26/20 = 352.413 is printed 352.42,
// 720.02/3 = 240.007 as 240.00), so the sizes are checked to 0.01.
TEST(RegionGrid, ReproducesThesisTables41And42) {
  const Box study = box({0, 0, 0}, {4757.16, 720.02, 7048.26});
  const ThesisRow rows[] = {
      {400, 12, 2, 18, 432, 396.43, 360.01, 391.57},  {350, 14, 2, 20, 560, 339.80, 360.01, 352.42},
      {300, 16, 2, 23, 736, 297.32, 360.01, 306.45},  {250, 19, 3, 28, 1596, 250.38, 240.00, 251.72},
      {200, 24, 4, 35, 3360, 198.22, 180.00, 201.38},
  };
  for (const auto& r : rows) {
    SCOPED_TRACE("m=" + std::to_string(r.m));
    const RegionGrid g = RegionGrid::make(study, r.m);
    EXPECT_EQ(g.dims[0], r.nx);
    EXPECT_EQ(g.dims[1], r.ny);
    EXPECT_EQ(g.dims[2], r.nz);
    EXPECT_EQ(g.count(), r.total);
    EXPECT_NEAR(g.size.x, r.sx, 0.01);
    EXPECT_NEAR(g.size.y, r.sy, 0.01);
    EXPECT_NEAR(g.size.z, r.sz, 0.01);
    EXPECT_EQ(g.requested_size, r.m);
  }
}

TEST(RegionGrid, RoundsHalfAwayFromZero) {
  // 250/100 = 2.5 → 3 regions; 249.9/100 → 2; a length below m/2 still gets one region.
  EXPECT_EQ(RegionGrid::make(box({0, 0, 0}, {250, 249.9, 10}), 100).dims, (std::array<int64_t, 3>{3, 2, 1}));
}

TEST(RegionGrid, IdAndIndexAreInverse) {
  const RegionGrid g = RegionGrid::make(box({0, 0, 0}, {5, 3, 4}), 1);
  ASSERT_EQ(g.count(), 60);
  for (int64_t id = 0; id < g.count(); ++id) {
    const auto i = g.index(id);
    EXPECT_EQ(g.id(i[0], i[1], i[2]), id);
  }
  EXPECT_EQ(g.id(1, 2, 3), 1 + 2 * 5 + 3 * 15);
}

TEST(RegionGrid, LocateOnBoundariesAgreesWithRegionBoxes) {
  const RegionGrid g = RegionGrid::make(box({-1.3, 0.1, 7}, {4757.16, 720.02, 7048.26}), 200);
  for (int64_t id = 0; id < g.count(); ++id) {
    const Box b = g.region_box(id);
    EXPECT_EQ(g.region_of(b.min), id) << "lower corner of region " << id;
    EXPECT_EQ(g.region_of(b.centre()), id);
  }
  // The study area's max corner belongs to the last region (closed upper end).
  EXPECT_EQ(g.region_of(g.bounds.max), g.count() - 1);
  // Outside points clamp to the edge regions.
  EXPECT_EQ(g.region_of({-1e9, -1e9, -1e9}), 0);
  EXPECT_EQ(g.region_of({1e9, 1e9, 1e9}), g.count() - 1);
  EXPECT_EQ(g.region_of({NAN, 0.2, 8}), 0);
}

TEST(RegionGrid, RegionBoxesTileTheStudyAreaExactly) {
  const RegionGrid g = RegionGrid::make(box({0.1, 0.2, 0.3}, {1.0, 2.0, 3.0}), 0.07);
  const Box first = g.region_box(0), last = g.region_box(g.count() - 1);
  EXPECT_EQ(first.min, g.bounds.min);
  EXPECT_EQ(last.max, g.bounds.max);
  // Neighbours share their boundary bit for bit.
  EXPECT_EQ(g.region_box(0).max.x, g.region_box(1).min.x);
}

TEST(RegionGrid, HugeOffsetsWithMillimetreRegionsDoNotMisplacePoints) {
  // A georeferenced case: 1e7 m offsets, 1 mm regions (1000 x 250 x 4, at the region cap).
  const glm::dvec3 lo{1e7, -2e7, 5e6};
  const RegionGrid g = RegionGrid::make(box(lo, lo + glm::dvec3{1.0, 0.25, 0.004}), 1e-3);
  ASSERT_EQ(g.dims, (std::array<int64_t, 3>{1000, 250, 4}));
  std::mt19937_64 rng(42);
  std::uniform_int_distribution<int64_t> ix(0, 999), iy(0, 249), iz(0, 3);
  std::uniform_real_distribution<double> frac(0.01, 0.99);
  for (int n = 0; n < 20000; ++n) {
    const int64_t i = ix(rng), j = iy(rng), k = iz(rng);
    const int64_t id = g.id(i, j, k);
    const Box b = g.region_box(id);
    const glm::dvec3 inside = b.min + glm::dvec3{frac(rng), frac(rng), frac(rng)} * (b.max - b.min);
    ASSERT_EQ(g.locate(inside), (std::array<int64_t, 3>{i, j, k})) << "point inside region " << id;
    ASSERT_EQ(g.region_of(b.min), id) << "lower corner of region " << id;
    // Within the coordinate tolerance below the lower corner (the largest double below it,
    // ~1.9e-9 m here) a point still counts as on the boundary: this region. Past it, the
    // previous region.
    if (i > 0) {
      const double tol = g.tolerance().x;
      ASSERT_EQ(g.locate({std::nextafter(b.min.x, -INFINITY), b.min.y, b.min.z})[0], i);
      ASSERT_EQ(g.locate({b.min.x - 2 * tol, b.min.y, b.min.z})[0], i - 1);
    }
  }
}

TEST(RegionGrid, ZeroExtentAxesGetOneRegionOfSizeZero) {
  // A 2D case (flat in z) and a single point.
  const RegionGrid flat = RegionGrid::make(box({0, 0, 0.5}, {10, 4, 0.5}), 2);
  EXPECT_EQ(flat.dims, (std::array<int64_t, 3>{5, 2, 1}));
  EXPECT_EQ(flat.size.z, 0.0);
  EXPECT_EQ(flat.locate({9.9, 3.9, 0.5}), (std::array<int64_t, 3>{4, 1, 0}));
  EXPECT_EQ(flat.locate({9.9, 3.9, 100.0})[2], 0);
  EXPECT_EQ(flat.region_box(0).extent().z, 0.0);

  const RegionGrid point = RegionGrid::make(box({3, 3, 3}, {3, 3, 3}), 1);
  EXPECT_EQ(point.count(), 1);
  EXPECT_EQ(point.size, glm::dvec3(0.0));
  EXPECT_EQ(point.region_of({3, 3, 3}), 0);
  EXPECT_EQ(point.region_of({-5, 8, 1e300}), 0);
  EXPECT_EQ(cfdtiles::voxel_of(point, 0, 3, {3, 3, 3}), (std::array<int64_t, 3>{0, 0, 0}));
}

TEST(RegionGrid, VoxelOfPoints) {
  const RegionGrid g = RegionGrid::make(box({0, 0, 0}, {8, 8, 8}), 4);  // 2x2x2 regions of 4
  const int64_t r = g.id(1, 0, 1);
  EXPECT_EQ(cfdtiles::voxel_of(g, r, 2, {4.0, 0.0, 7.99}), (std::array<int64_t, 3>{0, 0, 3}));
  EXPECT_EQ(cfdtiles::voxel_of(g, r, 2, {5.0, 1.0, 6.0}), (std::array<int64_t, 3>{1, 1, 2}));
  EXPECT_EQ(cfdtiles::voxel_of(g, r, 0, {5.0, 1.0, 6.0}), (std::array<int64_t, 3>{0, 0, 0}));
  // Points outside the region clamp into it.
  EXPECT_EQ(cfdtiles::voxel_of(g, r, 2, {100, -100, 8}), (std::array<int64_t, 3>{3, 0, 3}));
}

TEST(RegionGrid, RefusesBadInputAndStatesTheCap) {
  const Box b = box({0, 0, 0}, {1000, 1000, 1000});
  EXPECT_NE(error_of(b, 0).find("positive"), std::string::npos);
  EXPECT_NE(error_of(b, -5).find("positive"), std::string::npos);
  EXPECT_NE(error_of(b, NAN).find("positive"), std::string::npos);
  EXPECT_NE(error_of(box({0, 0, 0}, {INFINITY, 1, 1}), 1).find("finite"), std::string::npos);
  EXPECT_NE(error_of(box({0, 5, 0}, {1, 1, 1}), 1).find("min > max"), std::string::npos);

  const std::string cap = error_of(b, 1);  // 1000^3 = 1e9 regions
  EXPECT_NE(cap.find("1000000000"), std::string::npos) << cap;
  EXPECT_NE(cap.find("1000000 regions"), std::string::npos) << cap;
  // Exactly at the cap is allowed.
  EXPECT_EQ(RegionGrid::make(b, 10).count(), cfdtiles::kMaxRegions);
  // Overflowing axis counts do not wrap around.
  EXPECT_NE(error_of(box({0, 0, 0}, {1e300, 1e300, 1e300}), 1e-300).find("cap"), std::string::npos);
}

TEST(TileGeometry, EdgeVoxelsAndLodCap) {
  EXPECT_EQ(cfdtiles::tile_edge(0, 0), 1);
  EXPECT_EQ(cfdtiles::tile_edge(5, 1), 34);
  EXPECT_EQ(cfdtiles::tile_voxels(5, 1), 34 * 34 * 34);
  EXPECT_NO_THROW(cfdtiles::check_max_lod(cfdtiles::kMaxLod, 1, 3));
  try {
    cfdtiles::check_max_lod(10, 1, 3);
    FAIL() << "LoD 10 accepted";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("cap of 9"), std::string::npos) << msg;
    EXPECT_NE(msg.find("1026^3"), std::string::npos) << msg;
  }
  EXPECT_THROW(cfdtiles::check_max_lod(-1, 1, 1), std::invalid_argument);
  EXPECT_THROW(cfdtiles::check_max_lod(3, 2, 1), std::invalid_argument);
  EXPECT_THROW(cfdtiles::check_max_lod(3, 1, 0), std::invalid_argument);
}

}  // namespace
