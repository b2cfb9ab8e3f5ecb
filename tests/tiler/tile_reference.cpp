#include "tile_reference.hpp"

#include <algorithm>

namespace cfdtiles::build::testing {

TileReference::TileReference(const RegionGrid& grid, int max_lod, int halo, std::vector<int> components,
                             const std::vector<ReferenceCell>& cells)
    : grid_(grid), max_lod_(max_lod), halo_(halo), components_(std::move(components)) {
  for (int c : components_) {
    offset_.push_back(slots_);
    slots_ += c;
  }
  const auto slots = static_cast<size_t>(slots_);
  struct Sums {
    std::vector<long double> sum;
    std::vector<int64_t> count;
  };
  std::map<int64_t, std::vector<Sums>> sums;
  for (const ReferenceCell& cell : cells) {
    const int64_t r = grid_.region_of(cell.centre);
    auto& per_lod = sums[r];
    if (per_lod.empty())
      for (int d = 0; d <= max_lod_; ++d) {
        const auto n = static_cast<size_t>(int64_t{1} << (3 * d));
        per_lod.push_back(Sums{std::vector<long double>(n * slots, 0.0L), std::vector<int64_t>(n, 0)});
      }
    for (int d = 0; d <= max_lod_; ++d) {
      const auto v = voxel_of(grid_, r, d, cell.centre);
      const int64_t n = int64_t{1} << d;
      const auto at = static_cast<size_t>(v[0] + n * (v[1] + n * v[2]));
      Sums& s = per_lod[static_cast<size_t>(d)];
      for (size_t k = 0; k < slots; ++k) s.sum[at * slots + k] += cell.values[k];
      ++s.count[at];
    }
  }
  for (auto& [r, per_lod] : sums) {
    std::vector<Level> levels;
    for (int d = 0; d <= max_lod_; ++d) {
      const Sums& s = per_lod[static_cast<size_t>(d)];
      const int64_t n = int64_t{1} << d;
      Level lv{std::vector<double>(s.count.size() * slots), std::vector<uint8_t>(s.count.size(), 0)};
      for (int64_t z = 0; z < n; ++z)
        for (int64_t y = 0; y < n; ++y)
          for (int64_t x = 0; x < n; ++x) {
            const auto at = static_cast<size_t>(x + n * (y + n * z));
            if (s.count[at] > 0) {
              for (size_t k = 0; k < slots; ++k)
                lv.values[at * slots + k] = static_cast<double>(s.sum[at * slots + k] / s.count[at]);
              continue;
            }
            // No centre here: the parent's value (LoD 0 of a region with cells always has one).
            const Level& up = levels[static_cast<size_t>(d - 1)];
            const int64_t m = n / 2;
            const auto parent = static_cast<size_t>(x / 2 + m * (y / 2 + m * (z / 2)));
            for (size_t k = 0; k < slots; ++k) lv.values[at * slots + k] = up.values[parent * slots + k];
            lv.inferred[at] = 1;
          }
      levels.push_back(std::move(lv));
    }
    levels_.emplace(r, std::move(levels));
  }
}

const TileReference::Level& TileReference::owner(int64_t region, int lod, int64_t i, int64_t j, int64_t k,
                                                 size_t& voxel, bool& clamped) const {
  const int64_t n = int64_t{1} << lod;
  const auto idx = grid_.index(region);
  const int64_t g[3] = {idx[0] * n + i - halo_, idx[1] * n + j - halo_, idx[2] * n + k - halo_};
  std::array<int64_t, 3> o{};
  bool inside = true;
  for (size_t a = 0; a < 3; ++a) {
    o[a] = g[a] < 0 ? -1 : g[a] / n;
    inside &= g[a] >= 0 && o[a] < grid_.dims[a];
  }
  if (inside) {
    auto it = levels_.find(grid_.id(o[0], o[1], o[2]));
    if (it != levels_.end()) {
      voxel = static_cast<size_t>((g[0] - o[0] * n) + n * ((g[1] - o[1] * n) + n * (g[2] - o[2] * n)));
      clamped = false;
      return it->second[static_cast<size_t>(lod)];
    }
  }
  auto cl = [&](int64_t x) { return std::clamp<int64_t>(x - halo_, 0, n - 1); };
  voxel = static_cast<size_t>(cl(i) + n * (cl(j) + n * cl(k)));
  const bool own = i >= halo_ && i < n + halo_ && j >= halo_ && j < n + halo_ && k >= halo_ && k < n + halo_;
  clamped = !own;
  return levels_.at(region)[static_cast<size_t>(lod)];
}

template <class F>
void TileReference::for_each_voxel(int64_t region, int lod, F&& f) const {
  const int64_t e = (int64_t{1} << lod) + 2 * halo_;
  for (int64_t k = 0; k < e; ++k)
    for (int64_t j = 0; j < e; ++j)
      for (int64_t i = 0; i < e; ++i) {
        size_t voxel = 0;
        bool clamped = false;
        const Level& lv = owner(region, lod, i, j, k, voxel, clamped);
        f(lv, voxel, clamped);
      }
}

std::vector<double> TileReference::values(int64_t region, size_t quantity, int lod) const {
  const auto c = static_cast<size_t>(components_[quantity]);
  const auto first = static_cast<size_t>(offset_[quantity]), slots = static_cast<size_t>(slots_);
  std::vector<double> out;
  for_each_voxel(region, lod, [&](const Level& lv, size_t voxel, bool) {
    for (size_t q = 0; q < c; ++q) out.push_back(lv.values[voxel * slots + first + q]);
  });
  return out;
}

std::vector<uint8_t> TileReference::flags(int64_t region, int lod) const {
  std::vector<uint8_t> out;
  for_each_voxel(region, lod, [&](const Level& lv, size_t voxel, bool clamped) {
    out.push_back(static_cast<uint8_t>(lv.inferred[voxel] | (clamped ? 2 : 0)));
  });
  return out;
}

}  // namespace cfdtiles::build::testing
