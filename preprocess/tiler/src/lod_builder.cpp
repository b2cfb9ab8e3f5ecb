#include "cfdtiles/tiler/lod_builder.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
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
  sum_.resize(voxels * static_cast<size_t>(slots));
  comp_.resize(voxels * static_cast<size_t>(slots));
  count_.resize(voxels);
}

uint64_t RegionAccumulator::bytes_for(int max_lod, int slots) {
  const uint64_t n = uint64_t{1} << max_lod;
  return n * n * n * (16 * static_cast<uint64_t>(slots) + 12);
}

void RegionAccumulator::add(const std::array<uint16_t, 3>& v, const double* values) {
  const auto voxel = static_cast<size_t>(v[0] + n_ * (v[1] + n_ * v[2]));
  double* s = sum_.data() + voxel * static_cast<size_t>(slots_);
  double* c = comp_.data() + voxel * static_cast<size_t>(slots_);
  for (int i = 0; i < slots_; ++i) neumaier_add(s[i], c[i], values[i]);
  if (count_[voxel]++ == 0) touched_.push_back(static_cast<uint32_t>(voxel));
  ++cells_;
}

void RegionAccumulator::reset() {
  const auto k = static_cast<size_t>(slots_);
  for (const uint32_t v : touched_) {
    std::fill_n(sum_.data() + v * k, k, 0.0);
    std::fill_n(comp_.data() + v * k, k, 0.0);
    count_[v] = 0;
  }
  touched_.clear();
  cells_ = 0;
}

uint64_t pyramid_bytes(int max_lod, int slots) {
  uint64_t total = 0;
  for (int d = 0; d <= max_lod; ++d) {
    const uint64_t n = uint64_t{1} << d;
    total += n * n * n * (4 * static_cast<uint64_t>(slots) + 1);
  }
  return total;
}

namespace {

// min/max ({v} or {x, y, z, |v|}) of one voxel's components, merged into `min`/`max`.
inline void include(const float* p, int components, double* min, double* max) {
  double mag2 = 0;
  for (int c = 0; c < components; ++c) {
    const double x = p[c];
    min[c] = std::min(min[c], x);
    max[c] = std::max(max[c], x);
    mag2 += x * x;
  }
  if (components > 1) {
    const double mag = std::sqrt(mag2);
    min[components] = std::min(min[components], mag);
    max[components] = std::max(max[components], mag);
  }
}

// One level's sums while the pyramid is built: the finest level's live in the accumulator.
struct Sums {
  const double* sum;
  const double* comp;
  const uint64_t* count;
  std::vector<uint32_t> voxels;  // with cells, ascending
};

// dst (n^3 voxels of c floats) = src (the parent level, (n/2)^3) repeated 2 x 2 x 2: one row
// per parent row, then the row and the plane copied, so the cost is that of copying memory.
void upsample(const float* src, int64_t n, size_t c, float* dst) {
  const int64_t h = n / 2;
  const size_t row = static_cast<size_t>(n) * c, plane = row * static_cast<size_t>(n);
  for (int64_t z = 0; z < n; z += 2) {
    for (int64_t y = 0; y < n; y += 2) {
      float* r = dst + static_cast<size_t>(z) * plane + static_cast<size_t>(y) * row;
      const float* pr = src + static_cast<size_t>(h * (y / 2 + h * (z / 2))) * c;
      for (int64_t x = 0; x < h; ++x)
        for (size_t k = 0; k < c; ++k) r[(2 * x) * c + k] = r[(2 * x + 1) * c + k] = pr[static_cast<size_t>(x) * c + k];
      std::memcpy(r + row, r, row * sizeof(float));
    }
    float* pl = dst + static_cast<size_t>(z) * plane;
    std::memcpy(pl + plane, pl, plane * sizeof(float));
  }
}

// The measured voxels of every level (ascending) and their means (per quantity, in that order),
// bottom-up over the voxels with cells only, children in ascending voxel order (the order of
// the dense loops this replaces, so every sum is the same); sums of level d feed level d-1.
struct Measured {
  std::vector<std::vector<uint32_t>> voxels;        // [lod]
  std::vector<std::vector<std::vector<float>>> means;  // [lod][quantity]
};

Measured bottom_up(RegionAccumulator& acc, const ValueLayout& layout, const char* who) {
  const int max_lod = acc.max_lod();
  const int slots = acc.slots();
  if (slots != layout.record_slots()) throw std::invalid_argument(std::string(who) + ": value layout does not match accumulator");
  if (acc.cells() == 0) throw std::invalid_argument(std::string(who) + ": region has no cells");
  const auto nq = layout.components.size();
  const auto ks = static_cast<size_t>(slots);
  const auto levels = static_cast<size_t>(max_lod) + 1;
  Measured out;
  auto& measured = out.voxels;
  auto& means = out.means;
  measured.resize(levels);
  means.assign(levels, std::vector<std::vector<float>>(nq));
  Sums level{acc.sum(), acc.comp(), acc.count(), acc.touched()};
  std::sort(level.voxels.begin(), level.voxels.end());
  std::vector<double> psum, pcomp, next_sum, next_comp;
  std::vector<uint64_t> pcount, next_count;
  for (int d = max_lod; d >= 0; --d) {
    const auto di = static_cast<size_t>(d);
    const int64_t n = int64_t{1} << d;
    for (size_t q = 0; q < nq; ++q) means[di][q].reserve(level.voxels.size() * static_cast<size_t>(layout.components[q]));
    for (const uint32_t v : level.voxels) {
      const size_t wslot = v * ks + static_cast<size_t>(layout.slots);
      const double weight =
          layout.weighted ? level.sum[wslot] + level.comp[wslot] : static_cast<double>(level.count[v]);
      for (size_t q = 0; q < nq; ++q)
        for (int k = 0; k < layout.components[q]; ++k) {
          const size_t slot = v * ks + static_cast<size_t>(layout.offset[q] + k);
          means[di][q].push_back(static_cast<float>((level.sum[slot] + level.comp[slot]) / weight));
        }
    }
    if (d == 0) {
      measured[di] = std::move(level.voxels);
      break;
    }
    const int64_t h = n / 2;
    const auto pvox = static_cast<size_t>(h * h * h);
    next_sum.assign(pvox * ks, 0.0);
    next_comp.assign(pvox * ks, 0.0);
    next_count.assign(pvox, 0);
    std::vector<uint32_t> parents;
    for (const uint32_t v : level.voxels) {
      const int64_t x = v % n, y = (v / n) % n, z = v / (n * n);
      const auto p = static_cast<uint32_t>(x / 2 + h * (y / 2 + h * (z / 2)));
      if (next_count[p] == 0) parents.push_back(p);
      next_count[p] += level.count[v];
      for (size_t s = 0; s < ks; ++s) {
        neumaier_add(next_sum[p * ks + s], next_comp[p * ks + s], level.sum[v * ks + s]);
        neumaier_add(next_sum[p * ks + s], next_comp[p * ks + s], level.comp[v * ks + s]);
      }
    }
    std::sort(parents.begin(), parents.end());
    measured[di] = std::move(level.voxels);
    psum.swap(next_sum);
    pcomp.swap(next_comp);
    pcount.swap(next_count);
    level = Sums{psum.data(), pcomp.data(), pcount.data(), std::move(parents)};
  }

  return out;
}

}  // namespace

RegionPyramid build_pyramid(RegionAccumulator&& acc, const ValueLayout& layout) {
  const int max_lod = acc.max_lod();
  const auto nq = layout.components.size();
  Measured mv = bottom_up(acc, layout, "build_pyramid");
  auto& measured = mv.voxels;
  auto& means = mv.means;
  RegionPyramid pyr;
  pyr.cells = acc.cells();
  pyr.levels.resize(static_cast<size_t>(max_lod) + 1);

  // Top-down: every voxel first takes its parent's (already final) value, then the measured
  // ones their means; the others are inferred. A level's range is that of its measured voxels
  // and of the parents that keep at least one inferred child.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<uint8_t> measured_children;
  for (int d = 0; d <= max_lod; ++d) {
    const auto di = static_cast<size_t>(d);
    LodLevel& lv = pyr.levels[di];
    const int64_t n = int64_t{1} << d;
    const auto voxels = static_cast<size_t>(n * n * n);
    lv.lod = d;
    lv.n = n;
    lv.flags.assign(voxels, kFlagInferred);
    lv.inferred = static_cast<int64_t>(voxels - measured[di].size());
    lv.values.resize(nq);
    lv.min.resize(nq);
    lv.max.resize(nq);
    for (size_t q = 0; q < nq; ++q) {
      const auto c = static_cast<size_t>(layout.components[q]);
      const size_t k = c == 1 ? 1 : c + 1;
      lv.min[q].assign(k, inf);
      lv.max[q].assign(k, -inf);
      lv.values[q].resize(voxels * c);
      if (d > 0) upsample(pyr.levels[di - 1].values[q].data(), n, c, lv.values[q].data());
      const float* m = means[di][q].data();
      for (const uint32_t v : measured[di]) {
        std::copy_n(m, c, lv.values[q].data() + v * c);
        include(m, static_cast<int>(c), lv.min[q].data(), lv.max[q].data());
        m += c;
      }
    }
    for (const uint32_t v : measured[di]) lv.flags[v] = 0;
    if (d == 0) continue;
    const LodLevel& parent = pyr.levels[di - 1];
    const int64_t h = parent.n;
    measured_children.assign(static_cast<size_t>(h * h * h), 0);
    for (const uint32_t v : measured[di]) {
      const int64_t x = v % n, y = (v / n) % n, z = v / (n * n);
      ++measured_children[static_cast<size_t>(x / 2 + h * (y / 2 + h * (z / 2)))];
    }
    for (size_t p = 0; p < measured_children.size(); ++p)
      if (measured_children[p] < 8)
        for (size_t q = 0; q < nq; ++q) {
          const int c = layout.components[q];
          include(parent.values[q].data() + p * static_cast<size_t>(c), c, lv.min[q].data(), lv.max[q].data());
        }
  }
  acc.reset();
  return pyr;
}

void build_shell(RegionAccumulator&& acc, const ValueLayout& layout, RegionPyramid& shell) {
  const int max_lod = acc.max_lod();
  const auto nq = layout.components.size();
  const Measured mv = bottom_up(acc, layout, "build_shell");
  shell.cells = acc.cells();
  shell.levels.resize(static_cast<size_t>(max_lod) + 1);
  // The shell of a level: the voxels with a coordinate 0 or n-1. A shell voxel's parent is on
  // its parent level's shell, so the top-down pass of build_pyramid runs on shells alone.
  auto for_shell = [](int64_t n, auto&& fn) {
    for (int64_t z = 0; z < n; ++z)
      for (int64_t y = 0; y < n; ++y) {
        const bool side = z == 0 || z == n - 1 || y == 0 || y == n - 1;
        for (int64_t x = 0; x < n; x += side || x == n - 1 ? 1 : n - 1) fn(x, y, z);
      }
  };
  for (int d = 0; d <= max_lod; ++d) {
    const auto di = static_cast<size_t>(d);
    LodLevel& lv = shell.levels[di];
    const int64_t n = int64_t{1} << d, h = n / 2;
    const auto voxels = static_cast<size_t>(n * n * n);
    lv.lod = d;
    lv.n = n;
    lv.flags.resize(voxels);  // kept from region to region: only the shell is written and read
    lv.values.resize(nq);
    for (size_t q = 0; q < nq; ++q) {
      const auto c = static_cast<size_t>(layout.components[q]);
      lv.values[q].resize(voxels * c);
      float* dst = lv.values[q].data();
      const float* parent = d > 0 ? shell.levels[di - 1].values[q].data() : nullptr;
      for_shell(n, [&](int64_t x, int64_t y, int64_t z) {
        const auto v = static_cast<size_t>(x + n * (y + n * z));
        if (parent) std::copy_n(parent + static_cast<size_t>(x / 2 + h * (y / 2 + h * (z / 2))) * c, c, dst + v * c);
      });
      const float* m = mv.means[di][q].data();
      for (const uint32_t v : mv.voxels[di]) {
        std::copy_n(m, c, dst + v * c);
        m += c;
      }
    }
    for_shell(n, [&](int64_t x, int64_t y, int64_t z) { lv.flags[static_cast<size_t>(x + n * (y + n * z))] = kFlagInferred; });
    for (const uint32_t v : mv.voxels[di]) lv.flags[v] = 0;
  }
  acc.reset();
}

}  // namespace cfdtiles::build
