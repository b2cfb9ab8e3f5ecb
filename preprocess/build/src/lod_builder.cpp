#include "cfdtiles/build/lod_builder.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "cfdtiles/numeric.hpp"

namespace cfdtiles::build {

ValueLayout::ValueLayout(std::vector<int> comps, bool weights) : components(std::move(comps)), weighted(weights) {
  for (int c : components) {
    offset.push_back(slots);
    slots += c;
  }
}

RegionAccumulator::RegionAccumulator(int max_lod, int slots)
    : max_lod_(max_lod), slots_(slots), n_(int64_t{1} << max_lod) {
  const auto voxels = static_cast<size_t>(n_ * n_ * n_);
  sum_.assign(voxels * static_cast<size_t>(slots), 0.0);
  comp_.assign(voxels * static_cast<size_t>(slots), 0.0);
  count_.assign(voxels, 0);
}

uint64_t RegionAccumulator::bytes_for(int max_lod, int slots) {
  const uint64_t n = uint64_t{1} << max_lod;
  return n * n * n * (16 * static_cast<uint64_t>(slots) + 8);
}

void RegionAccumulator::add(const std::array<uint16_t, 3>& v, const double* values) {
  const auto voxel = static_cast<size_t>(v[0] + n_ * (v[1] + n_ * v[2]));
  double* s = sum_.data() + voxel * static_cast<size_t>(slots_);
  double* c = comp_.data() + voxel * static_cast<size_t>(slots_);
  for (int i = 0; i < slots_; ++i) neumaier_add(s[i], c[i], values[i]);
  ++count_[voxel];
  ++cells_;
}

uint64_t pyramid_bytes(int max_lod, int slots) {
  uint64_t total = 0;
  for (int d = 0; d <= max_lod; ++d) {
    const uint64_t n = uint64_t{1} << d;
    total += n * n * n * (4 * static_cast<uint64_t>(slots) + 1);
  }
  return total;
}

void value_range(const float* values, size_t voxels, int components, std::vector<double>& min,
                 std::vector<double>& max) {
  const double inf = std::numeric_limits<double>::infinity();
  const size_t k = components == 1 ? 1 : static_cast<size_t>(components) + 1;
  min.assign(k, inf);
  max.assign(k, -inf);
  for (size_t v = 0; v < voxels; ++v) {
    const float* p = values + v * static_cast<size_t>(components);
    double mag2 = 0;
    for (int c = 0; c < components; ++c) {
      const double x = p[c];
      min[c] = std::min(min[c], x);
      max[c] = std::max(max[c], x);
      mag2 += x * x;
    }
    if (components > 1) {
      const double mag = std::sqrt(mag2);
      min[k - 1] = std::min(min[k - 1], mag);
      max[k - 1] = std::max(max[k - 1], mag);
    }
  }
}

RegionPyramid build_pyramid(RegionAccumulator&& acc, const ValueLayout& layout) {
  const int max_lod = acc.max_lod();
  const int slots = acc.slots();
  if (slots != layout.record_slots())
    throw std::invalid_argument("build_pyramid: value layout does not match accumulator");
  if (acc.cells() == 0) throw std::invalid_argument("build_pyramid: region has no cells");
  const auto nq = layout.components.size();
  RegionPyramid pyr;
  pyr.cells = acc.cells();
  pyr.levels.resize(static_cast<size_t>(max_lod) + 1);

  // Bottom-up: means where a voxel has cells; sums of level d feed level d-1.
  std::vector<double> sum = std::move(acc.sum_), comp = std::move(acc.comp_);
  std::vector<uint64_t> count = std::move(acc.count_);
  for (int d = max_lod; d >= 0; --d) {
    LodLevel& lv = pyr.levels[static_cast<size_t>(d)];
    const int64_t n = int64_t{1} << d;
    const auto voxels = static_cast<size_t>(n * n * n);
    lv.lod = d;
    lv.n = n;
    lv.flags.assign(voxels, 0);
    lv.values.resize(nq);
    for (size_t q = 0; q < nq; ++q) lv.values[q].assign(voxels * static_cast<size_t>(layout.components[q]), 0.0f);
    for (size_t v = 0; v < voxels; ++v) {
      if (count[v] == 0) {
        lv.flags[v] = kFlagInferred;
        ++lv.inferred;
        continue;
      }
      const size_t wslot = v * static_cast<size_t>(slots) + static_cast<size_t>(layout.slots);
      const double weight = layout.weighted ? sum[wslot] + comp[wslot] : static_cast<double>(count[v]);
      for (size_t q = 0; q < nq; ++q) {
        const int c = layout.components[q];
        for (int k = 0; k < c; ++k) {
          const size_t slot = v * static_cast<size_t>(slots) + static_cast<size_t>(layout.offset[q] + k);
          lv.values[q][v * static_cast<size_t>(c) + static_cast<size_t>(k)] =
              static_cast<float>((sum[slot] + comp[slot]) / weight);
        }
      }
    }
    if (d == 0) break;
    // Parent level: children visited in voxel order, so the result is deterministic.
    const int64_t h = n / 2;
    const auto pvox = static_cast<size_t>(h * h * h);
    std::vector<double> psum(pvox * static_cast<size_t>(slots), 0.0), pcomp(pvox * static_cast<size_t>(slots), 0.0);
    std::vector<uint64_t> pcount(pvox, 0);
    for (int64_t z = 0; z < n; ++z)
      for (int64_t y = 0; y < n; ++y)
        for (int64_t x = 0; x < n; ++x) {
          const auto v = static_cast<size_t>(x + n * (y + n * z));
          if (count[v] == 0) continue;
          const auto p = static_cast<size_t>(x / 2 + h * (y / 2 + h * (z / 2)));
          pcount[p] += count[v];
          for (int s = 0; s < slots; ++s) {
            const size_t ci = v * static_cast<size_t>(slots) + static_cast<size_t>(s);
            const size_t pi = p * static_cast<size_t>(slots) + static_cast<size_t>(s);
            neumaier_add(psum[pi], pcomp[pi], sum[ci]);
            neumaier_add(psum[pi], pcomp[pi], comp[ci]);
          }
        }
    sum.swap(psum);
    comp.swap(pcomp);
    count.swap(pcount);
  }

  // Top-down: an inferred voxel takes its parent's (already final) value.
  for (int d = 1; d <= max_lod; ++d) {
    LodLevel& lv = pyr.levels[static_cast<size_t>(d)];
    const LodLevel& parent = pyr.levels[static_cast<size_t>(d) - 1];
    const int64_t n = lv.n, h = parent.n;
    for (int64_t z = 0; z < n; ++z)
      for (int64_t y = 0; y < n; ++y)
        for (int64_t x = 0; x < n; ++x) {
          const auto v = static_cast<size_t>(x + n * (y + n * z));
          if (!(lv.flags[v] & kFlagInferred)) continue;
          const auto p = static_cast<size_t>(x / 2 + h * (y / 2 + h * (z / 2)));
          for (size_t q = 0; q < nq; ++q) {
            const auto c = static_cast<size_t>(layout.components[q]);
            for (size_t k = 0; k < c; ++k) lv.values[q][v * c + k] = parent.values[q][p * c + k];
          }
        }
  }
  for (auto& lv : pyr.levels) {
    lv.min.resize(nq);
    lv.max.resize(nq);
    const auto voxels = static_cast<size_t>(lv.n * lv.n * lv.n);
    for (size_t q = 0; q < nq; ++q)
      value_range(lv.values[q].data(), voxels, layout.components[q], lv.min[q], lv.max[q]);
  }
  return pyr;
}

}  // namespace cfdtiles::build
