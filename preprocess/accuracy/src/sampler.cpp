#include "cfdtiles/accuracy/sampler.hpp"

#include <algorithm>
#include <cmath>

namespace cfdtiles::accuracy {

SamplePoint locate_sample(const RegionGrid& grid, const Box& box, int64_t region, const TileGeometry& g,
                          const glm::dvec3& p) {
  SamplePoint s;
  const auto v = voxel_of(grid, region, g.lod, p);
  const int64_t n = g.edge();
  const double per_axis = std::ldexp(1.0, g.lod);
  for (int d = 0; d < 3; ++d) {
    s.nearest[d] = v[d] + g.halo;
    const double length = box.max[d] - box.min[d];
    if (!(length > 0)) {
      s.lo[d] = s.hi[d] = s.nearest[d];
      s.frac[d] = 0;
      continue;
    }
    const double u = std::clamp((p[d] - box.min[d]) / length, 0.0, 1.0);
    const double t = std::clamp(g.halo + u * per_axis - 0.5, 0.0, static_cast<double>(n - 1));
    const double f = std::floor(t);
    s.lo[d] = static_cast<int64_t>(f);
    s.hi[d] = std::min<int64_t>(s.lo[d] + 1, n - 1);
    s.frac[d] = t - f;
  }
  return s;
}

namespace {
size_t offset(const TileGeometry& g, int64_t x, int64_t y, int64_t z) {
  const int64_t n = g.edge();
  return static_cast<size_t>(((z * n + y) * n + x) * g.components);
}
}  // namespace

void sample_nearest(std::span<const float> tile, const TileGeometry& g, const SamplePoint& s, std::span<double> out) {
  const size_t o = offset(g, s.nearest[0], s.nearest[1], s.nearest[2]);
  for (int c = 0; c < g.components; ++c) out[c] = tile[o + c];
}

namespace {
// The 8 corners around the point: tile offset and trilinear weight of each.
struct Corners {
  std::array<size_t, 8> offset{};
  std::array<double, 8> weight{};
};

Corners corners(const TileGeometry& g, const SamplePoint& s) {
  Corners c;
  for (int corner = 0; corner < 8; ++corner) {
    double w = 1;
    int64_t idx[3];
    for (int d = 0; d < 3; ++d) {
      const bool high = (corner >> d) & 1;
      idx[d] = high ? s.hi[d] : s.lo[d];
      w *= high ? s.frac[d] : 1 - s.frac[d];
    }
    c.offset[corner] = offset(g, idx[0], idx[1], idx[2]);
    c.weight[corner] = w;
  }
  return c;
}

void blend(std::span<const float> tile, const TileGeometry& g, const Corners& c, double scale, std::span<double> out) {
  for (int k = 0; k < g.components; ++k) out[k] = 0;
  for (int corner = 0; corner < 8; ++corner) {
    const double w = c.weight[corner] * scale;
    if (w == 0) continue;  // also keeps a NaN-free result where a zero-weight corner is odd
    for (int k = 0; k < g.components; ++k) out[k] += w * static_cast<double>(tile[c.offset[corner] + k]);
  }
}
}  // namespace

void sample_trilinear(std::span<const float> tile, const TileGeometry& g, const SamplePoint& s, std::span<double> out) {
  blend(tile, g, corners(g, s), 1.0, out);
}

void sample_trilinear_measured(std::span<const float> tile, std::span<const float> flags, const TileGeometry& g,
                               const SamplePoint& s, std::span<double> out) {
  Corners c = corners(g, s);
  double measured = 0;
  for (int corner = 0; corner < 8; ++corner) {
    // Flags have one value per texel: the value offset divided by the component count.
    if (!texel_measured(flags[c.offset[corner] / static_cast<size_t>(g.components)])) continue;
    measured += c.weight[corner];
  }
  if (!(measured > 0)) {
    blend(tile, g, c, 1.0, out);  // no measured texel with weight: plain trilinear
    return;
  }
  for (int corner = 0; corner < 8; ++corner)
    if (!texel_measured(flags[c.offset[corner] / static_cast<size_t>(g.components)])) c.weight[corner] = 0;
  blend(tile, g, c, 1.0 / measured, out);
}

}  // namespace cfdtiles::accuracy
