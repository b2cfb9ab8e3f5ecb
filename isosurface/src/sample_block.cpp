#include "cfdtiles/isosurface/sample_block.hpp"

#include <algorithm>

namespace cfdtiles::iso {
namespace {

// The neighbour of `index` offset by (dx, dy, dz), -1 outside the grid.
int64_t neighbour(const RegionGrid& g, const std::array<int64_t, 3>& index, int dx, int dy, int dz) {
  const std::array<int64_t, 3> j = {index[0] + dx, index[1] + dy, index[2] + dz};
  for (int d = 0; d < 3; ++d)
    if (j[d] < 0 || j[d] >= g.dims[d]) return -1;
  return g.id(j[0], j[1], j[2]);
}

// The local voxels [lo, hi) of the block that neighbour offset o (-1, 0, 1) covers, and the
// first voxel of that neighbour they read.
struct Span {
  int64_t lo, hi, src;
};
Span span(int o, int64_t n) {
  if (o < 0) return {-1, 0, n - 1};
  if (o == 0) return {0, n, 0};
  return {n, n + 2, 0};
}

}  // namespace

std::vector<int64_t> block_regions(const Manifest& m, int64_t region) {
  std::vector<int64_t> out;
  const auto index = m.grid.index(region);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int64_t r = neighbour(m.grid, index, dx, dy, dz);
        if (r >= 0 && m.region(r)) out.push_back(r);
      }
  return out;
}

void gather_block(const Manifest& m, const TileStore& tiles, int lod, int64_t region, SampleBlock& block) {
  const int64_t n = int64_t{1} << lod;
  block.n = n;
  block.stride = n + 3;
  const auto total = static_cast<size_t>(block.stride * block.stride * block.stride);
  block.values.assign(total, 0.0f);
  block.has.assign(total, 0);
  block.all = true;
  const auto index = m.grid.index(region);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int64_t r = neighbour(m.grid, index, dx, dy, dz);
        const float* src = r >= 0 ? tiles.voxels(r) : nullptr;
        if (!src) {
          block.all = false;
          continue;
        }
        const Span sx = span(dx, n), sy = span(dy, n), sz = span(dz, n);
        // Beyond the last voxel of a neighbour there is none (n = 1: the block's n+1 plane
        // would be the neighbour's second voxel).
        const int64_t wx = std::min(sx.hi - sx.lo, n - sx.src), wy = std::min(sy.hi - sy.lo, n - sy.src),
                      wz = std::min(sz.hi - sz.lo, n - sz.src);
        if (wx < sx.hi - sx.lo || wy < sy.hi - sy.lo || wz < sz.hi - sz.lo) block.all = false;
        for (int64_t k = 0; k < wz; ++k)
          for (int64_t j = 0; j < wy; ++j) {
            const float* row = src + ((sz.src + k) * n + sy.src + j) * n + sx.src;
            const size_t at = block.at(sx.lo, sy.lo + j, sz.lo + k);
            std::copy(row, row + wx, block.values.begin() + static_cast<std::ptrdiff_t>(at));
            std::fill_n(block.has.begin() + static_cast<std::ptrdiff_t>(at), wx, uint8_t{1});
          }
      }
}

}  // namespace cfdtiles::iso
