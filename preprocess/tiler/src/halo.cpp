#include "cfdtiles/tiler/halo.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace cfdtiles::build {
namespace {

int free_axes(int t) {
  const auto d = direction_offset(t);
  return (d[0] == 0) + (d[1] == 0) + (d[2] == 0);
}

uint64_t part_voxels(int lod, int t) {
  const uint64_t n = uint64_t{1} << lod;
  uint64_t v = 1;
  for (int i = 0; i < free_axes(t); ++i) v *= n;
  return v;
}

// Offset of LoD `lod` inside the part record of direction t.
uint64_t lod_offset(int lod, int t, int slots) {
  uint64_t off = 0;
  for (int d = 0; d < lod; ++d) off += part_bytes(d, t, slots);
  return off;
}

// Index inside a part of direction t of the own voxel (x, y, z): the free axes, x fastest.
uint64_t part_index(int t, int64_t n, int64_t x, int64_t y, int64_t z) {
  const auto d = direction_offset(t);
  const int64_t c[3] = {x, y, z};
  uint64_t idx = 0, mul = 1;
  for (int a = 0; a < 3; ++a)
    if (d[a] == 0) {
      idx += static_cast<uint64_t>(c[a]) * mul;
      mul *= static_cast<uint64_t>(n);
    }
  return idx;
}

// Where a tile voxel's value comes from.
struct Source {
  int t = 13;  // 13: own voxel `own`; else neighbour part of direction t at `index`
  size_t own = 0;
  uint64_t index = 0;
  bool clamped = false;
};

Source locate(const NeighbourParts& nb, int64_t n, int64_t x, int64_t y, int64_t z) {
  const int dx = x < 0 ? -1 : (x >= n ? 1 : 0);
  const int dy = y < 0 ? -1 : (y >= n ? 1 : 0);
  const int dz = z < 0 ? -1 : (z >= n ? 1 : 0);
  Source s;
  const int t = direction_index(dx, dy, dz);
  if (t != 13 && nb.present(t)) {
    // Coordinates in the neighbour: the crossed axes wrap to its far side; the part of
    // direction 26 - t is indexed by the remaining (free) axes, which are unchanged.
    s.t = t;
    s.index = part_index(26 - t, n, x, y, z);
    return s;
  }
  const int64_t cx = std::clamp<int64_t>(x, 0, n - 1), cy = std::clamp<int64_t>(y, 0, n - 1),
                cz = std::clamp<int64_t>(z, 0, n - 1);
  s.own = static_cast<size_t>(cx + n * (cy + n * cz));
  s.clamped = t != 13;
  return s;
}

}  // namespace

uint64_t part_bytes(int lod, int t, int slots) { return part_voxels(lod, t) * (4 * static_cast<uint64_t>(slots) + 1); }

uint64_t part_record_bytes(int max_lod, int t, int slots) { return lod_offset(max_lod + 1, t, slots); }

uint64_t part_record_offset(int max_lod, int t, int slots) {
  uint64_t off = 0;
  for (int u = 0; u < t; ++u)
    if (u != 13) off += part_record_bytes(max_lod, u, slots);
  return off;
}

uint64_t region_parts_bytes(int max_lod, int slots) { return part_record_offset(max_lod, kDirections, slots); }

std::vector<uint8_t> extract_parts(const RegionPyramid& pyr, const ValueLayout& layout) {
  const int max_lod = static_cast<int>(pyr.levels.size()) - 1;
  std::vector<uint8_t> out(region_parts_bytes(max_lod, layout.slots));
  uint8_t* p = out.data();
  for (int t = 0; t < kDirections; ++t) {
    if (t == 13) continue;
    const auto d = direction_offset(t);
    for (const LodLevel& lv : pyr.levels) {
      const int64_t n = lv.n;
      // The fixed coordinate on each crossed axis: 0 toward -1, n-1 toward +1.
      auto range = [&](int a, int64_t& lo, int64_t& hi) {
        lo = d[a] < 0 ? 0 : (d[a] > 0 ? n - 1 : 0);
        hi = d[a] == 0 ? n : lo + 1;
      };
      int64_t x0, x1, y0, y1, z0, z1;
      range(0, x0, x1);
      range(1, y0, y1);
      range(2, z0, z1);
      for (size_t q = 0; q < layout.components.size(); ++q) {
        const auto c = static_cast<size_t>(layout.components[q]);
        for (int64_t z = z0; z < z1; ++z)
          for (int64_t y = y0; y < y1; ++y)
            for (int64_t x = x0; x < x1; ++x) {
              const auto v = static_cast<size_t>(x + n * (y + n * z));
              std::memcpy(p, lv.values[q].data() + v * c, 4 * c);
              p += 4 * c;
            }
      }
      for (int64_t z = z0; z < z1; ++z)
        for (int64_t y = y0; y < y1; ++y)
          for (int64_t x = x0; x < x1; ++x) *p++ = lv.flags[static_cast<size_t>(x + n * (y + n * z))];
    }
  }
  if (p != out.data() + out.size()) throw std::logic_error("extract_parts: record size mismatch");
  return out;
}

void assemble_values(const RegionPyramid& pyr, const ValueLayout& layout, const NeighbourParts& nb, int lod, size_t q,
                     int halo, std::vector<float>& out) {
  const LodLevel& lv = pyr.levels.at(static_cast<size_t>(lod));
  const int64_t n = lv.n, N = n + 2 * halo;
  const auto c = static_cast<size_t>(layout.components[q]);
  out.resize(static_cast<size_t>(N * N * N) * c);
  // Byte offset of quantity q inside one part at this LoD, per direction.
  auto q_offset = [&](int t) {
    uint64_t off = 0;
    for (size_t u = 0; u < q; ++u) off += part_voxels(lod, t) * 4 * static_cast<uint64_t>(layout.components[u]);
    return off;
  };
  for (int64_t k = 0; k < N; ++k)
    for (int64_t j = 0; j < N; ++j) {
      float* row = out.data() + static_cast<size_t>(N * (j + N * k)) * c;
      const int64_t y = j - halo, z = k - halo;
      const bool inner_row = y >= 0 && y < n && z >= 0 && z < n;
      for (int64_t i = 0; i < N; ++i) {
        const int64_t x = i - halo;
        if (inner_row && x == 0) {  // the region's own row in one copy
          std::memcpy(row + static_cast<size_t>(i) * c, lv.values[q].data() + static_cast<size_t>(n * (y + n * z)) * c,
                      4 * c * static_cast<size_t>(n));
          i += n - 1;
          continue;
        }
        const Source s = locate(nb, n, x, y, z);
        float* dst = row + static_cast<size_t>(i) * c;
        if (s.t == 13) {
          std::memcpy(dst, lv.values[q].data() + s.own * c, 4 * c);
        } else {
          const auto& part = nb.part[static_cast<size_t>(s.t)];
          const int pt = 26 - s.t;
          const uint64_t off = lod_offset(lod, pt, layout.slots) + q_offset(pt) + s.index * 4 * c;
          std::memcpy(dst, part.data() + off, 4 * c);
        }
      }
    }
}

void assemble_flags(const RegionPyramid& pyr, const ValueLayout& layout, const NeighbourParts& nb, int lod, int halo,
                    std::vector<uint8_t>& out) {
  const LodLevel& lv = pyr.levels.at(static_cast<size_t>(lod));
  const int64_t n = lv.n, N = n + 2 * halo;
  out.resize(static_cast<size_t>(N * N * N));
  for (int64_t k = 0; k < N; ++k)
    for (int64_t j = 0; j < N; ++j)
      for (int64_t i = 0; i < N; ++i) {
        const int64_t y = j - halo, z = k - halo;
        if (i == halo && y >= 0 && y < n && z >= 0 && z < n) {  // the region's own row in one copy
          std::memcpy(out.data() + static_cast<size_t>(i + N * (j + N * k)),
                      lv.flags.data() + static_cast<size_t>(n * (y + n * z)), static_cast<size_t>(n));
          i += n - 1;
          continue;
        }
        const Source s = locate(nb, n, i - halo, j - halo, k - halo);
        uint8_t& dst = out[static_cast<size_t>(i + N * (j + N * k))];
        if (s.t == 13) {
          dst = static_cast<uint8_t>(lv.flags[s.own] | (s.clamped ? kFlagClamped : 0));
        } else {
          const int pt = 26 - s.t;
          const uint64_t off = lod_offset(lod, pt, layout.slots) + part_voxels(lod, pt) * 4 * layout.slots + s.index;
          dst = nb.part[static_cast<size_t>(s.t)][off];
        }
      }
}

}  // namespace cfdtiles::build
