#pragma once
// Cells split into ranges of `per_range` consecutive cells (the last one may be shorter), as
// both centre streams group their records; a record names a cell by its index local to its
// range.
#include <algorithm>
#include <cstddef>
#include <cstdint>

namespace cfdtiles::foam {

struct CellRanges {
  int64_t n_cells = 0;
  int64_t per_range = 1;

  size_t count() const { return static_cast<size_t>((n_cells + per_range - 1) / per_range); }
  int64_t begin(size_t r) const { return static_cast<int64_t>(r) * per_range; }
  int64_t end(size_t r) const { return std::min(n_cells, begin(r) + per_range); }
  size_t range_of(int64_t cell) const { return static_cast<size_t>(cell / per_range); }
  uint32_t local(int64_t cell, size_t r) const { return static_cast<uint32_t>(cell - begin(r)); }
};

}  // namespace cfdtiles::foam
