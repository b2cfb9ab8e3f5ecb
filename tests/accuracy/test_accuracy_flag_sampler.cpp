// The flag-aware trilinear sampler (sampler.hpp) against a brute-force reference on small
// hand-made tiles. The reference does not pick 8 corners: it weights every texel of the
// tile with the tent function prod_d max(0, 1 - |t_d - i_d|) of the texel coordinate t,
// keeps the measured texels (flag bit 0 clear) and renormalises, or falls back to all
// texels when no measured one has weight. Agreement means the corner selection, the
// renormalisation and the fallback are right, halo and clamped border included.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "cfdtiles/accuracy/sampler.hpp"

using namespace cfdtiles;
using namespace cfdtiles::accuracy;

namespace {

struct Tile {
  RegionGrid grid = RegionGrid::make(Box{{0, 0, 0}, {1, 1, 1}}, 1.0);
  TileGeometry g;
  std::vector<float> values, flags;
  Tile(int lod, int components, unsigned seed, double inferred_share) : g{lod, 1, components} {
    std::mt19937 rng(seed);
    std::uniform_real_distribution<float> value(-10, 10);
    std::uniform_real_distribution<double> coin(0, 1);
    values.resize(g.values());
    for (float& v : values) v = value(rng);
    flags.resize(static_cast<size_t>(tile_voxels(lod, 1)));
    // Bit 0 inferred with the given share; bit 1 (clamped) at random, it must not matter.
    for (float& f : flags) f = static_cast<float>((coin(rng) < inferred_share ? 1 : 0) | (coin(rng) < 0.3 ? 2 : 0));
  }
  SamplePoint at(const glm::dvec3& p) const { return locate_sample(grid, grid.region_box(0), 0, g, p); }
};

// Brute force over every texel, from the region-local position (region [0,1]^3).
std::vector<double> reference(const Tile& t, const glm::dvec3& p) {
  const int64_t n = t.g.edge();
  const double per_axis = std::ldexp(1.0, t.g.lod);
  double tc[3];
  for (int d = 0; d < 3; ++d) tc[d] = std::clamp(t.g.halo + p[d] * per_axis - 0.5, 0.0, static_cast<double>(n - 1));
  const int c = t.g.components;
  std::vector<double> all(c, 0.0), measured(c, 0.0);
  double w_measured = 0;
  for (int64_t z = 0; z < n; ++z)
    for (int64_t y = 0; y < n; ++y)
      for (int64_t x = 0; x < n; ++x) {
        const int64_t i[3] = {x, y, z};
        double w = 1;
        for (int d = 0; d < 3; ++d) w *= std::max(0.0, 1.0 - std::fabs(tc[d] - static_cast<double>(i[d])));
        if (w == 0) continue;
        const size_t texel = static_cast<size_t>((z * n + y) * n + x);
        const bool is_measured = (static_cast<int>(t.flags[texel]) & 1) == 0;
        if (is_measured) w_measured += w;
        for (int k = 0; k < c; ++k) {
          const double v = t.values[texel * static_cast<size_t>(c) + static_cast<size_t>(k)];
          all[k] += w * v;
          if (is_measured) measured[k] += w * v;
        }
      }
  if (w_measured > 0)
    for (double& v : measured) v /= w_measured;
  return w_measured > 0 ? measured : all;
}

std::vector<glm::dvec3> points(unsigned seed, int count) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<glm::dvec3> out = {{0, 0, 0}, {1, 1, 1}, {0.5, 0.5, 0.5}, {0, 0.37, 1}, {0.25, 0.75, 0.125}};
  for (int i = 0; i < count; ++i) out.push_back({u(rng), u(rng), u(rng)});
  return out;
}

void expect_matches_reference(const Tile& t, unsigned seed) {
  std::vector<double> out(t.g.components);
  for (const glm::dvec3& p : points(seed, 400)) {
    sample_trilinear_measured(t.values, t.flags, t.g, t.at(p), out);
    const std::vector<double> ref = reference(t, p);
    for (int k = 0; k < t.g.components; ++k)
      ASSERT_NEAR(out[k], ref[k], 1e-9) << "lod " << t.g.lod << " p " << p.x << " " << p.y << " " << p.z << " c " << k;
  }
}

}  // namespace

TEST(FlagAwareSampler, MatchesBruteForceOnRandomScalarTiles) {
  for (int lod = 0; lod <= 2; ++lod)
    for (double share : {0.2, 0.5, 0.85}) expect_matches_reference(Tile(lod, 1, 7u + lod, share), 11u + lod);
}

TEST(FlagAwareSampler, MatchesBruteForceOnARandomVectorTile) { expect_matches_reference(Tile(2, 3, 5u, 0.6), 3u); }

// Flag-aware sampling equals plain trilinear on `t` at 200 random points, to `tol`.
void expect_plain(const Tile& t, unsigned seed, double tol) {
  double a[1], b[1];
  for (const glm::dvec3& p : points(seed, 200)) {
    const SamplePoint sp = t.at(p);
    sample_trilinear(t.values, t.g, sp, a);
    sample_trilinear_measured(t.values, t.flags, t.g, sp, b);
    EXPECT_NEAR(a[0], b[0], tol);
  }
}

TEST(FlagAwareSampler, NoInferredTexelIsPlainTrilinear) { expect_plain(Tile(2, 1, 21u, 0.0), 4u, 1e-12); }

// All inferred: the fallback is the plain sampler itself, bit for bit.
TEST(FlagAwareSampler, AllInferredFallsBackToPlainTrilinear) { expect_plain(Tile(1, 1, 9u, 1.0), 5u, 0.0); }

TEST(FlagAwareSampler, OneMeasuredTexelAmongInferredGivesItsValue) {
  // LoD 1, halo 1: texel (2,2,2) is region voxel (1,1,1), centre (0.75, 0.75, 0.75).
  Tile t(1, 1, 13u, 1.0);
  const int64_t n = t.g.edge();
  const size_t measured = static_cast<size_t>((2 * n + 2) * n + 2);
  t.flags[measured] = 2;  // clamped bit only: still measured
  double out[1], plain[1];
  for (const glm::dvec3& p : {glm::dvec3{0.75, 0.75, 0.75}, glm::dvec3{0.6, 0.9, 0.55}, glm::dvec3{0.3, 0.3, 0.3}}) {
    const SamplePoint sp = t.at(p);
    sample_trilinear_measured(t.values, t.flags, t.g, sp, out);
    EXPECT_FLOAT_EQ(out[0], t.values[measured]) << p.x;
    sample_trilinear(t.values, t.g, sp, plain);
    if (p.x != 0.75) {
      EXPECT_NE(plain[0], out[0]);  // the plain sampler blends in the inferred ones
    }
  }
  // Far from it (weight 0): nothing measured around the point, so plain trilinear.
  const SamplePoint far = t.at({0.05, 0.05, 0.05});
  sample_trilinear_measured(t.values, t.flags, t.g, far, out);
  sample_trilinear(t.values, t.g, far, plain);
  EXPECT_EQ(out[0], plain[0]);
}

TEST(FlagAwareSampler, ZeroLengthAxisUsesTheBinnedLayerOnly) {
  // 2D study area: z has length 0; the layer below or above must never get weight.
  const RegionGrid grid = RegionGrid::make(Box{{0, 0, 5}, {1, 1, 5}}, 1.0);
  const TileGeometry g{1, 1, 1};
  const int64_t n = g.edge();
  std::vector<float> values(g.values(), 100.0f), flags(g.values(), 0.0f);
  for (int64_t y = 0; y < n; ++y)
    for (int64_t x = 0; x < n; ++x) values[static_cast<size_t>((1 * n + y) * n + x)] = 1.0f;  // layer z = 1
  const SamplePoint sp = locate_sample(grid, grid.region_box(0), 0, g, {0.4, 0.6, 5});
  double out[1];
  sample_trilinear_measured(values, flags, g, sp, out);
  EXPECT_EQ(out[0], 1.0);
}
