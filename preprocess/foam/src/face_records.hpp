#pragma once
// Face records and the last step of OpenFOAM's cell-centre computation, shared by the two
// centre streams (centres.cpp: any face order; centres_ordered.cpp: upper-triangular order).
#include <algorithm>
#include <cstdint>
#include <glm/vec3.hpp>
#include <span>
#include <vector>

#include "geometry.hpp"
#include "huge_pages.hpp"

namespace cfdtiles::foam {

inline constexpr uint32_t kNoCell = UINT32_MAX;

// One face as seen from one cell range: both of its cells when both lie in the range (the
// common case), otherwise one record per range with the other side kNoCell.
struct FaceRec {
  glm::dvec3 centre;
  glm::dvec3 area;  // OpenFOAM's Sf: pointing out of the owner
  uint32_t own;     // local to the range, or kNoCell
  uint32_t nei;     // local to the range, or kNoCell
};
static_assert(sizeof(FaceRec) == 56, "the spill files and the memory plan assume 56 B per record");

// Read buffers of the files open during a face pass (faces and its second cursor, owner,
// neighbour, and in the ordered stream a second faces/owner pair for the boundary; 1 MiB each),
// the face chunk arrays, and the ordered stream's overshoot of the record cap (a chunk's
// records are placed before the cap is checked: up to 2 x 32k records, 3.5 MiB): not
// available to records.
inline constexpr uint64_t kIoReserve = 12ull << 20;

// Memory the records may use: the budget less the points held in memory and the read buffers,
// never less than a quarter of the budget (a budget that small is exceeded by the buffers).
inline uint64_t record_budget(uint64_t budget, uint64_t point_bytes) {
  uint64_t fixed = point_bytes + kIoReserve;
  return fixed < budget * 3 / 4 ? budget - fixed : budget / 4;
}

// The centres of the range being handed out and the cursor into them (both streams): next()
// gives out chunks of them until done(), then the stream computes the next range.
struct RangeOutput {
  HugeVector<glm::dvec3> cells;
  HugeVector<double> volumes;  // parallel to cells (empty for the vertex average)
  int64_t first = 0;   // cell index of cells[0]
  size_t pos = 0;      // next cell to hand out
  int64_t handed = 0;  // cell index of the first cell of the last chunk handed out
  bool done() const { return pos == cells.size(); }
  std::vector<double> chunk_volumes;  // the volumes of the last chunk handed out
  void hand_out(std::vector<glm::dvec3>& out, size_t max_cells) {
    size_t n = std::min(std::max<size_t>(1, max_cells), cells.size() - pos);
    out.assign(cells.begin() + static_cast<std::ptrdiff_t>(pos), cells.begin() + static_cast<std::ptrdiff_t>(pos + n));
    if (volumes.size() == cells.size())
      chunk_volumes.assign(volumes.begin() + static_cast<std::ptrdiff_t>(pos),
                           volumes.begin() + static_cast<std::ptrdiff_t>(pos + n));
    handed = first + static_cast<int64_t>(pos);
    pos += n;
  }
};

// Per-range work arrays, kept between ranges so that their pages are faulted in once.
struct CentreScratch {
  std::vector<int32_t> count;
  HugeVector<PyramidSum> sums;
};

// Centres of cells [lo, hi) of a range of n cells from all the records that touch them (in
// `parts`, in the order given): cEst = mean of the face centres, then the pyramid
// decomposition about it (geometry.hpp). `out` and the scratch arrays must hold n entries;
// disjoint [lo, hi) may run on different threads (each cell's sums keep the record order, so
// the split does not change a bit). The volumes go to `vol` (OpenFOAM's cellVols: the sum of
// the 3 x pyramid volumes, times 1/3). Returns the local index of a cell without faces, or -1.
inline int64_t centres_from_records(std::initializer_list<std::span<const FaceRec>> parts, size_t lo, size_t hi,
                                    HugeVector<glm::dvec3>& out, HugeVector<double>& vol, CentreScratch& s) {
  const uint32_t l = static_cast<uint32_t>(lo), h = static_cast<uint32_t>(hi);
  auto mine = [&](uint32_t c) { return c >= l && c < h; };  // kNoCell is never in range
  for (size_t c = lo; c < hi; ++c) {
    out[c] = glm::dvec3(0.0);
    s.count[c] = 0;
    s.sums[c] = PyramidSum{};
  }
  for (auto part : parts)
    for (const FaceRec& f : part) {
      if (mine(f.own)) {
        out[f.own] += f.centre;
        ++s.count[f.own];
      }
      if (mine(f.nei)) {
        out[f.nei] += f.centre;
        ++s.count[f.nei];
      }
    }
  for (size_t c = lo; c < hi; ++c) {
    if (s.count[c] == 0) return static_cast<int64_t>(c);
    out[c] /= static_cast<double>(s.count[c]);
  }
  for (auto part : parts)
    for (const FaceRec& f : part) {
      if (mine(f.own)) s.sums[f.own].add(f.centre, f.area, out[f.own]);
      if (mine(f.nei)) s.sums[f.nei].add(f.centre, -f.area, out[f.nei]);
    }
  for (size_t c = lo; c < hi; ++c) {
    out[c] = s.sums[c].centre(out[c]);
    vol[c] = s.sums[c].volume3 * (1.0 / 3.0);
  }
  return -1;
}

// Sizes the output and scratch arrays for a range of n cells.
inline void size_for_range(size_t n, RangeOutput& out, CentreScratch& s) {
  out.cells.resize(n);
  out.volumes.resize(n);
  s.count.resize(n);
  s.sums.resize(n);
}

}  // namespace cfdtiles::foam
