// Unit tests of the accuracy library's pieces: compensated sums, the p99 histogram, the
// error summary's edge cases (range 0, |old| < eps, non-finite samples) and the samplers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "cfdtiles/accuracy/error_stats.hpp"
#include "cfdtiles/accuracy/sampler.hpp"

using namespace cfdtiles;
using namespace cfdtiles::accuracy;

TEST(CompensatedSum, KeepsTinyTermsNextToALargeOne) {
  CompensatedSum s;
  double naive = 1.0;
  s.add(1.0);
  for (int i = 0; i < 10'000'000; ++i) {
    s.add(1e-16);
    naive += 1e-16;
  }
  EXPECT_EQ(naive, 1.0);  // the plain sum loses every term
  EXPECT_NEAR(s.value(), 1.0 + 1e-9, 1e-15);
}

TEST(ErrorHistogram, P99IsATightUpperBound) {
  ErrorHistogram h;
  for (int i = 1; i <= 1000; ++i) h.add(i * 1e-3);
  const double p99 = h.quantile(0.99);
  EXPECT_GE(p99, 0.990);
  EXPECT_LE(p99, 0.990 * 1.0471);
  EXPECT_EQ(h.count(), 1000);
}

TEST(ErrorHistogram, ZerosAndExtremes) {
  ErrorHistogram h;
  EXPECT_EQ(h.quantile(0.99), 0.0);  // empty
  for (int i = 0; i < 99; ++i) h.add(0.0);
  h.add(1e-300);
  EXPECT_EQ(h.quantile(0.99), 0.0);   // 99 of 100 are exact zeros
  EXPECT_EQ(h.quantile(1.0), 1e-16);  // the underflow bin's edge
  h.add(1e300);
  EXPECT_TRUE(std::isinf(h.quantile(1.0)));
}

TEST(ErrorStats, BasicMetrics) {
  ErrorStats s(10.0, 1e-6 * 10.0);
  s.add(1.0, 2.0);  // |e| = 1, rel 0.5
  s.add(4.0, 1.0);  // |e| = 3, rel 3
  const ErrorSummary r = s.summary(10.0);
  EXPECT_EQ(r.count, 2);
  EXPECT_DOUBLE_EQ(r.mae, 2.0);
  EXPECT_DOUBLE_EQ(r.rmse, std::sqrt(5.0));
  EXPECT_DOUBLE_EQ(r.nrmse, std::sqrt(5.0) / 10.0);
  EXPECT_DOUBLE_EQ(r.max_abs, 3.0);
  EXPECT_LE(r.p99_abs, 3.0);
  EXPECT_GE(r.p99_abs, 3.0 / 1.0471);
  EXPECT_DOUBLE_EQ(r.mean_rel, 1.75);
}

TEST(ErrorStats, RangeZeroNeverDivides) {
  ErrorStats exact(0.0, 0.0);
  for (int i = 0; i < 5; ++i) exact.add(3.25, 3.25);
  ErrorSummary r = exact.summary(0.0);
  EXPECT_EQ(r.nrmse, 0.0);
  EXPECT_TRUE(r.nrmse_defined);
  EXPECT_EQ(r.max_abs, 0.0);
  EXPECT_EQ(r.p99_abs, 0.0);

  ErrorStats off(0.0, 0.0);
  off.add(3.5, 3.25);
  r = off.summary(0.0);
  EXPECT_FALSE(r.nrmse_defined);
  EXPECT_TRUE(std::isfinite(r.nrmse));
}

TEST(ErrorStats, RelativeErrorLeavesOutNearZeroCells) {
  ErrorStats s(1.0, 1e-6);
  s.add(1e-3, 0.0);   // |old| = 0: excluded
  s.add(1e-3, 1e-9);  // below eps: excluded
  s.add(1.1, 1.0);    // rel 0.1
  const ErrorSummary r = s.summary(1.0);
  EXPECT_EQ(r.rel_count, 1);
  EXPECT_EQ(r.rel_excluded, 2);
  EXPECT_NEAR(r.mean_rel, 0.1, 1e-12);
}

TEST(ErrorStats, NonFiniteSamplesAreCountedNotSummed) {
  ErrorStats s(1.0, 0.0);
  s.add(std::numeric_limits<double>::quiet_NaN(), 1.0);
  s.add(std::numeric_limits<double>::infinity(), 1.0);
  s.add(1.0, 1.0);
  const ErrorSummary r = s.summary(1.0);
  EXPECT_EQ(r.non_finite, 2);
  EXPECT_EQ(r.count, 1);
  EXPECT_EQ(r.rmse, 0.0);
}

TEST(ErrorStats, HugeValuesDoNotOverflow) {
  ErrorStats s(2e30, 1e-6 * 2e30);
  s.add(1e30, -1e30);
  const ErrorSummary r = s.summary(2e30);
  EXPECT_DOUBLE_EQ(r.rmse, 2e30);
  EXPECT_DOUBLE_EQ(r.nrmse, 1.0);
}

namespace {
// One region [0,1]^3 at LoD 1 with halo 1: the tile holds f at each voxel centre, halo
// voxels at the centres one voxel outside the region (as a neighbour with the same linear
// field would give).
double linear(double x, double y, double z) { return 1 + 2 * x - 3 * y + 0.5 * z; }

struct LinearTile {
  RegionGrid grid = RegionGrid::make(Box{{0, 0, 0}, {1, 1, 1}}, 1.0);
  TileGeometry g{1, 1, 1};
  std::vector<float> values;
  LinearTile() {
    const int64_t n = g.edge();
    values.resize(g.values());
    for (int64_t z = 0; z < n; ++z)
      for (int64_t y = 0; y < n; ++y)
        for (int64_t x = 0; x < n; ++x) {
          auto c = [&](int64_t i) { return (static_cast<double>(i) - g.halo + 0.5) / 2.0; };
          values[(z * n + y) * n + x] = static_cast<float>(linear(c(x), c(y), c(z)));
        }
  }
};
}  // namespace

TEST(Sampler, TrilinearReproducesALinearFieldInsideTheRegion) {
  LinearTile t;
  const Box box = t.grid.region_box(0);
  for (glm::dvec3 p :
       {glm::dvec3{0.5, 0.5, 0.5}, glm::dvec3{0.01, 0.99, 0.3}, glm::dvec3{0.0, 0.0, 0.0}, glm::dvec3{1.0, 1.0, 1.0}}) {
    const SamplePoint sp = locate_sample(t.grid, box, 0, t.g, p);
    double out[1];
    sample_trilinear(t.values, t.g, sp, out);
    EXPECT_NEAR(out[0], linear(p.x, p.y, p.z), 1e-6) << p.x << " " << p.y << " " << p.z;
  }
}

TEST(Sampler, NearestIsTheBinnedVoxel) {
  LinearTile t;
  const Box box = t.grid.region_box(0);
  const SamplePoint sp = locate_sample(t.grid, box, 0, t.g, {0.2, 0.7, 0.9});
  EXPECT_EQ(sp.nearest, (std::array<int64_t, 3>{1, 2, 2}));  // voxel (0,1,1) + halo
  double out[1];
  sample_nearest(t.values, t.g, sp, out);
  EXPECT_NEAR(out[0], linear(0.25, 0.75, 0.75), 1e-6);
}

TEST(Sampler, ZeroLengthAxisUsesTheBinnedLayer) {
  // A 2D study area: z has length 0, so every cell is in layer 0 of each tile.
  const RegionGrid grid = RegionGrid::make(Box{{0, 0, 5}, {1, 1, 5}}, 1.0);
  const TileGeometry g{2, 1, 1};
  const SamplePoint sp = locate_sample(grid, grid.region_box(0), 0, g, {0.5, 0.5, 5});
  EXPECT_EQ(sp.lo[2], 1);
  EXPECT_EQ(sp.hi[2], 1);
  EXPECT_EQ(sp.frac[2], 0.0);
}

TEST(Sampler, LargeOffsetKeepsSubMillimetrePositions) {
  // 1e7 m offset, 1 cm region, LoD 3: voxels of 1.25 mm must still be told apart.
  const RegionGrid grid = RegionGrid::make(Box{{1e7, 1e7, 0}, {1e7 + 0.01, 1e7 + 0.01, 0.01}}, 0.01);
  const TileGeometry g{3, 1, 1};
  const SamplePoint sp = locate_sample(grid, grid.region_box(0), 0, g, {1e7 + 0.0044, 1e7 + 0.0001, 0.0099});
  EXPECT_EQ(sp.nearest, (std::array<int64_t, 3>{4, 1, 8}));        // voxels (3, 0, 7) + halo
  EXPECT_NEAR(sp.frac[0], 1 + 0.0044 / 0.01 * 8 - 0.5 - 4, 1e-6);  // t = 4.02
}
