#pragma once
// Pass 2 of the build for one region: voxel sums at the finest LoD, then the LoD pyramid.
// A voxel's value is the mean of its cells: by count (the thesis' rule) or weighted by the
// cells' volumes (ValueLayout::weighted).
//
// Sums are kept per value slot (all components of all quantities side by side) with
// Neumaier compensation, so a voxel's mean does not depend on the order its cells arrive
// in: a decomposed case and its reconstructed twin give the same tiles. Coarser LoDs sum
// their 8 children, so a parent's mean is exactly the mean of all cells below it. A voxel
// without cells takes its parent's value and is flagged inferred (docs/design.md "Levels of
// detail"; LoD 0 of a region with cells always has cells).
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "cfdtiles/tiler/zeroed_allocator.hpp"

namespace cfdtiles::build {

inline constexpr uint8_t kFlagInferred = 1;
inline constexpr uint8_t kFlagClamped = 2;

// Where each quantity's components sit among the value slots of a cell. With `weighted`
// (--weights volume) a cell's record holds its values times its weight and, after them, the
// weight itself: voxel means are then sum(w v) / sum(w) instead of sum(v) / cells.
struct ValueLayout {
  std::vector<int> components;  // per quantity: 1 or 3
  std::vector<int> offset;      // per quantity: first slot
  int slots = 0;                // value slots (the quantities' components)
  bool weighted = false;
  int record_slots() const { return slots + (weighted ? 1 : 0); }
  explicit ValueLayout(std::vector<int> comps = {}, bool weighted = false);
};

class RegionAccumulator;
struct RegionPyramid;
RegionPyramid build_pyramid(RegionAccumulator&& acc, const ValueLayout& layout);

class RegionAccumulator {
 public:
  RegionAccumulator(int max_lod, int slots);
  // Bytes held for a given LoD and slot count (for the memory plan).
  static uint64_t bytes_for(int max_lod, int slots);
  void add(const std::array<uint16_t, 3>& voxel, const double* values);  // voxel at max LoD
  // Back to no cells, keeping the arrays (zeroes only the voxels that had cells), so one
  // accumulator serves region after region without allocating or clearing all its voxels.
  void reset();
  int max_lod() const { return max_lod_; }
  int slots() const { return slots_; }
  int64_t cells() const { return cells_; }
  // Neumaier sum and compensation per voxel*slots + slot, cell count per voxel.
  const double* sum() const { return sum_.data(); }
  const double* comp() const { return comp_.data(); }
  const uint64_t* count() const { return count_.data(); }
  // The voxels with cells, in the order their first cell came.
  const std::vector<uint32_t>& touched() const { return touched_; }

 private:
  friend RegionPyramid build_pyramid(RegionAccumulator&& acc, const ValueLayout& layout);
  int max_lod_, slots_;
  int64_t n_;
  int64_t cells_ = 0;
  // All zero where no cell came (zeroed_allocator.hpp: untouched pages are never faulted in).
  std::vector<double, ZeroedAllocator<double>> sum_, comp_;
  std::vector<uint64_t, ZeroedAllocator<uint64_t>> count_;
  std::vector<uint32_t> touched_;
};

struct LodLevel {
  int lod = 0;
  int64_t n = 1;                           // voxels per axis
  std::vector<std::vector<float>> values;  // per quantity: n^3 * components, x fastest
  std::vector<uint8_t> flags;              // n^3; bit 0 = inferred
  int64_t inferred = 0;
  std::vector<std::vector<double>> min, max;  // per quantity: {v} or {x, y, z, |v|}
};

struct RegionPyramid {
  std::vector<LodLevel> levels;  // lod 0 .. max_lod
  int64_t cells = 0;
};

// Bytes the pyramid of one region takes (for the memory plan).
uint64_t pyramid_bytes(int max_lod, int slots);

// Consumes the accumulator's cells: it is reset() afterwards, ready for another region. Work is
// in proportion to the voxels with cells, apart from filling the inferred voxels of the
// (dense) float levels.
RegionPyramid build_pyramid(RegionAccumulator&& acc, const ValueLayout& layout);

// What the halo needs of a pyramid, for less: `shell`'s levels get build_pyramid's values and
// flags on the voxels with a coordinate 0 or n-1 (what extract_parts reads; the other voxels
// hold anything, min/max and inferred are not set), without filling the inner voxels. `shell`
// keeps its arrays from one call to the next. Consumes the accumulator as build_pyramid does.
void build_shell(RegionAccumulator&& acc, const ValueLayout& layout, RegionPyramid& shell);

}  // namespace cfdtiles::build
