// Translation invariance of the region grid (coordinates offset by 1e7 m): a case
// and the same case moved by T (every coordinate rounded to fl(x + T), as cfdtiles-synth
// --offset and a georeferenced mesh do) must get the same region counts, and every cell
// centre the same region and voxel. Tolerance stated in grid.hpp (kCoordinateUlps).
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "cfdtiles/grid.hpp"

namespace {

using cfdtiles::Box;
using cfdtiles::RegionGrid;
using Index = std::array<int64_t, 3>;

// The box moved by t, each bound rounded once (what a translated mesh's bounding box is).
Box moved(const Box& b, const glm::dvec3& t) { return Box{b.min + t, b.max + t}; }

// How far max - min of a box translated by t can be from the untranslated extent: each bound
// is rounded to half an ulp of its magnitude (< eps/2 * |x|), the subtraction adds at most
// as much again.
double extent_error(const Box& b, int d) {
  const double scale = std::max(std::fabs(b.min[d]), std::fabs(b.max[d]));
  return 1.5 * std::numeric_limits<double>::epsilon() * scale;
}

TEST(GridTranslation, KnifeEdgeRegionCountIsTheSameAtAnOffsetOf1e7) {
  // 0.02 / 0.008 = 2.5 and 0.012 / 0.008 = 1.5: ties, which round up (half away from zero).
  const Box origin{{0, 0, 0}, {0.02, 0.02, 0.012}};
  const glm::dvec3 offset{1e7, 1e7, 0};
  const Box far = moved(origin, offset);
  // The knife edge is real: at 1e7 the doubles give an x extent 4.5e-10 m short of 0.02, and
  // a tolerance-free round() (the old rule) makes 2 regions of it.
  ASSERT_LT(far.extent().x, 0.02);
  ASSERT_EQ(std::round(far.extent().x / 0.008), 2.0);

  const RegionGrid a = RegionGrid::make(origin, 0.008), b = RegionGrid::make(far, 0.008);
  EXPECT_EQ(a.dims, (Index{3, 3, 2}));
  EXPECT_EQ(b.dims, a.dims);
  for (int d = 0; d < 3; ++d) {
    // Sizes differ only by the bounds' rounding spread over the regions: <= 2.8e-10 m here.
    EXPECT_NEAR(b.size[d], a.size[d], extent_error(far, d) / static_cast<double>(a.dims[d])) << "axis " << d;
  }
  // Negative offsets too (the tie rule is on the extent, which is positive).
  EXPECT_EQ(RegionGrid::make(moved(origin, -offset), 0.008).dims, a.dims);
}

TEST(GridTranslation, DecimalBoundsAtTheOriginAreTiesToo) {
  // 0.12 - 0.1 = 0.019999999999999997 in doubles: still 2.5 regions of 0.008.
  EXPECT_EQ(RegionGrid::make({{0.1, 0, 0}, {0.12, 1, 1}}, 0.008).dims[0], 3);
  // The thesis study area is nowhere near a tie (closest: 7048.26 / 300 = 23.494).
  EXPECT_EQ(RegionGrid::make({{0, 0, 0}, {4757.16, 720.02, 7048.26}}, 300).dims, (Index{16, 2, 23}));
}

// Region counts over translations 0, 1e3, 1e5, 1e7 (both signs, x and y) for L/m = k + 1/2 + delta:
// an exact tie (delta = 0) and deltas on either side past the tolerance band. Inside the band
// (within tolerance/m + the bounds' rounding/m of a tie) the answer may depend on the offset; the
// band is at most 9e-6 regions wide for 8 mm regions at 1e7 m, and this is the only place it can.
TEST(GridTranslation, RegionCountsDoNotDependOnTranslationNearHalfIntegers) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> kk(0, 40);
  std::uniform_real_distribution<double> log_m(-3, 2), unit(0, 1);
  const double shifts[] = {0, 1e3, -1e3, 1e5, -1e5, 1e7, -1e7};
  int checked = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    const double m = std::pow(10.0, log_m(rng));
    const int k = kk(rng);
    // Worst band over the shifts: tolerance at 1e7 plus the extent error, in regions.
    const Box widest{{1e7, 0, 0}, {1e7 + 50 * m, 0, 0}};
    const double band = (cfdtiles::coordinate_tolerance(1e7, 1e7 + 50 * m) + extent_error(widest, 0)) / m;
    const int kind = trial % 3;  // 0: exact tie, 1: above, 2: below
    const double delta = kind == 0 ? 0.0 : (kind == 1 ? 1 : -1) * band * (1.5 + 100 * unit(rng));
    const double length = (k + 0.5 + delta) * m;
    if (!(length > 0)) continue;
    const int64_t expected = std::max<int64_t>(1, kind == 2 ? k : k + 1);
    const Box base{{0, 0, 0}, {length, length, length}};
    for (double s : shifts) {
      for (const glm::dvec3 t : {glm::dvec3{s, 0, 0}, glm::dvec3{0, s, 0}, glm::dvec3{s, s, 0}}) {
        const RegionGrid g = RegionGrid::make(moved(base, t), m);
        ASSERT_EQ(g.dims, (Index{expected, expected, expected}))
            << "L/m = " << k << " + 0.5 + " << delta << ", m = " << m << ", shift " << t.x << "," << t.y;
        ++checked;
      }
    }
  }
  EXPECT_GT(checked, 50000);
}

// Cell centres on region and voxel faces, as the reader computes them from translated points:
// c = (fl(x_i + T) + fl(x_{i+1} + T)) / 2. The expected region and voxel come from exact integer
// arithmetic in half-cells (a centre on a face belongs to the upper side). Two layouts: regions
// of 11.5 cells (a centre on the region face) and of 12 cells (LoD 3 voxels of 1.5 cells: a
// centre on every third voxel face). At least one translated centre lies below its face in
// doubles, so a tolerance-free rule would have put it on the lower side: the test can fail.
TEST(GridTranslation, CentresOnFacesBinTheSameAtAnOffset) {
  constexpr int kLod = 3;
  struct Layout {
    int cells;           // per axis, 1 mm each
    int64_t half_cells;  // per region (2 regions per axis)
  };
  int below_face = 0, compared = 0;
  for (const Layout layout : {Layout{23, 23}, Layout{24, 24}}) {
    const double length = layout.cells * 0.001, cell = length / layout.cells;
    const double m = length / 2;
    const Box origin{{0, 0, 0}, {length, length, length}};
    for (const double s : {0.0, 1e3, 1e5, 1e7, -1e7}) {
      const glm::dvec3 t{s, s, 0};
      const RegionGrid g = RegionGrid::make(moved(origin, t), m);
      ASSERT_EQ(g.dims, (Index{2, 2, 2}));
      for (int i = 0; i < layout.cells; ++i) {
        const double lo = i * cell, hi = (i + 1) * cell;
        const double cx = 0.5 * ((lo + s) + (hi + s)), cz = 0.5 * (lo + hi);
        const glm::dvec3 p{cx, cx, cz};
        const int64_t at = 2 * i + 1;  // the centre, in half-cells from the origin
        const int64_t r = std::min<int64_t>(at / layout.half_cells, 1);
        ASSERT_EQ(g.locate(p), (Index{r, r, r})) << "cell " << i << " at shift " << s;
        const int64_t region = g.region_of(p);
        const Box box = g.region_box(region);
        for (int lod = 0; lod <= kLod; ++lod) {
          const int64_t n = int64_t{1} << lod;
          const int64_t v = std::min<int64_t>((at - r * layout.half_cells) * n / layout.half_cells, n - 1);
          ASSERT_EQ(cfdtiles::voxel_of(g, region, lod, p), (Index{v, v, v}))
              << "cell " << i << " LoD " << lod << " at shift " << s;
          // The face below the centre, in the translated grid's own doubles (as edge() has it).
          const double face = box.min.x + (box.max.x - box.min.x) * static_cast<double>(v) / static_cast<double>(n);
          if (lod == kLod && cx < face) ++below_face;
        }
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 5 * (23 + 24));
  EXPECT_GT(below_face, 0) << "no translated centre fell below its face: the test would not catch the old rule";
}

// Random translated cell centres near faces (within 10x the tolerance, or far from them):
// voxel_of at LoD d is voxel_of at LoD d+1 halved, for every point, so that the builder, which
// bins at the finest LoD only, and a reference that bins at each LoD agree.
TEST(GridTranslation, VoxelOfCoarserLodIsTheFinerOneHalved) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> unit(0, 1);
  std::uniform_int_distribution<int> face(0, 512);
  const Box box{{1e7, -1e7, 5}, {1e7 + 0.025, -1e7 + 0.02, 5.012}};
  const RegionGrid g = RegionGrid::make(box, 0.008);
  ASSERT_EQ(g.dims, (Index{3, 3, 2}));
  const glm::dvec3 tol = g.tolerance();
  for (int n = 0; n < 20000; ++n) {
    glm::dvec3 p;
    for (int d = 0; d < 3; ++d) {
      const double at = box.min[d] + box.extent()[d] * face(rng) / 512.0;
      p[d] = n % 2 ? at + (unit(rng) - 0.5) * 20 * tol[d] : box.min[d] + box.extent()[d] * unit(rng);
    }
    const int64_t r = g.region_of(p);
    auto fine = cfdtiles::voxel_of(g, r, 9, p);
    for (int lod = 8; lod >= 0; --lod) {
      const auto coarse = cfdtiles::voxel_of(g, r, lod, p);
      for (int d = 0; d < 3; ++d) ASSERT_EQ(coarse[d], fine[d] / 2) << "point " << n << " LoD " << lod;
      fine = coarse;
    }
  }
}

// locate() and voxel_of() (a fast path when a point is clear of every face, a settle against the
// exact faces otherwise) against the rule written out: the last index whose face, as region_box()
// has it, minus the tolerance, is <= x. Points anywhere, near faces (within 0..20 tolerances), on
// faces and on the next doubles beside them; boxes at the origin and up to 1e7 away.
TEST(GridTranslation, LocateVoxelOfAndThePointBinnerFollowTheRuleExactly) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> unit(0, 1);
  const glm::dvec3 origins[] = {{0, 0, 0}, {0.1, -0.3, 2}, {1e5, 1e3, 0}, {1e7, -1e7, 5e6}};
  for (const glm::dvec3& o : origins) {
    const Box box{o, o + glm::dvec3{0.02, 0.03, 0.012}};
    const RegionGrid g = RegionGrid::make(box, 0.004);
    const glm::dvec3 tol = g.tolerance();
    // The streaming binner (one per LoD, kept across points: its last-region cache is
    // exercised by points of the same and of other regions) must agree bit for bit.
    std::vector<cfdtiles::PointBinner> binners;
    for (int lod = 0; lod <= 4; ++lod) binners.emplace_back(g, lod);
    for (int n = 0; n < 20000; ++n) {
      glm::dvec3 p;
      Index face_index{};
      for (int d = 0; d < 3; ++d) {
        face_index[d] = static_cast<int64_t>(unit(rng) * static_cast<double>(g.dims[d]));
        const double face =
            g.region_box(g.id(d == 0 ? face_index[0] : 0, d == 1 ? face_index[1] : 0, d == 2 ? face_index[2] : 0))
                .min[d];
        switch (n % 4) {
          case 0:
            p[d] = box.min[d] + box.extent()[d] * (1.2 * unit(rng) - 0.1);
            break;
          case 1:
            p[d] = face + (unit(rng) - 0.5) * 40 * tol[d];
            break;
          case 2:
            p[d] = face;
            break;
          default:
            p[d] = std::nextafter(face - tol[d], n % 8 < 4 ? -INFINITY : INFINITY);
            break;
        }
      }
      Index want{};
      for (int d = 0; d < 3; ++d) {
        for (int64_t i = 1; i < g.dims[d]; ++i) {
          const double face = g.region_box(g.id(d == 0 ? i : 0, d == 1 ? i : 0, d == 2 ? i : 0)).min[d];
          if (p[d] >= face - tol[d]) want[d] = i;
        }
      }
      ASSERT_EQ(g.locate(p), want) << "point " << n << " origin " << o.x;
      const int64_t r = g.region_of(p);
      const Box b = g.region_box(r);
      for (int lod = 0; lod <= 4; ++lod) {
        const int64_t cells = int64_t{1} << lod;
        Index vwant{};
        for (int d = 0; d < 3; ++d)
          for (int64_t j = 1; j < cells; ++j) {
            const double face = b.min[d] + (b.max[d] - b.min[d]) * static_cast<double>(j) / static_cast<double>(cells);
            if (p[d] >= face - tol[d]) vwant[d] = j;
          }
        ASSERT_EQ(cfdtiles::voxel_of(g, r, lod, p), vwant) << "point " << n << " LoD " << lod << " origin " << o.x;
        const auto bin = binners[static_cast<size_t>(lod)].bin(p);
        ASSERT_EQ(bin.region, r) << "point " << n << " LoD " << lod << " origin " << o.x;
        ASSERT_EQ(bin.voxel, vwant) << "point " << n << " LoD " << lod << " origin " << o.x;
      }
    }
  }
}

TEST(GridTranslation, ToleranceScalesWithTheCoordinatesAndContainsUsesIt) {
  EXPECT_EQ(cfdtiles::coordinate_tolerance(0, 0), 0.0);
  EXPECT_DOUBLE_EQ(cfdtiles::coordinate_tolerance(-1e7, 3), 32 * std::numeric_limits<double>::epsilon() * 1e7);
  const RegionGrid g = RegionGrid::make({{1e7, 0, 0}, {1e7 + 1, 1, 1}}, 0.5);
  const double t = g.tolerance().x;
  EXPECT_NEAR(t, 7.1e-8, 0.1e-8);
  EXPECT_TRUE(g.contains({1e7 - 0.5 * t, 0.5, 0.5}));
  EXPECT_FALSE(g.contains({1e7 - 2 * t, 0.5, 0.5}));
  EXPECT_TRUE(g.contains({1e7 + 1 + 0.5 * t, 1, 0}));
  EXPECT_FALSE(g.contains({NAN, 0.5, 0.5}));
  // Within the tolerance below a boundary is on it: the upper region; past it, the lower one.
  const double edge = g.region_box(1).min.x;
  EXPECT_EQ(g.locate({edge - 0.5 * t, 0, 0})[0], 1);
  EXPECT_EQ(g.locate({edge - 2 * t, 0, 0})[0], 0);
}

}  // namespace
