#pragma once
// Face records and the last step of OpenFOAM's cell-centre computation, shared by the two
// centre streams (centres.cpp: any face order; centres_ordered.cpp: upper-triangular order):
// how a face becomes records, the centres of a range from its records, and the stream's loop
// that computes the ranges in cell order and hands out their centres.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <glm/vec3.hpp>
#include <span>
#include <string>
#include <vector>

#include "cell_ranges.hpp"
#include "cfdtiles/foam/case.hpp"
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

// The records of a face whose centre and area `rec` holds, between `own` and `nei` (-1: a
// boundary face): put(range, record, owner_side) gets one for the owner's range, naming the
// neighbour too when it lies in the same range, and else one more for the neighbour's range.
template <class Put>
inline void place_face(FaceRec rec, int64_t own, int64_t nei, const CellRanges& ranges, Put&& put) {
  const size_t ro = ranges.range_of(own);
  rec.own = ranges.local(own, ro);
  rec.nei = kNoCell;
  if (nei >= 0) {
    const size_t rn = ranges.range_of(nei);
    if (rn == ro)
      rec.nei = ranges.local(nei, ro);
    else
      put(rn, FaceRec{rec.centre, rec.area, kNoCell, ranges.local(nei, rn)}, false);
  }
  put(ro, rec, true);
}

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

// The loop of both streams: the ranges are finalised (their centres computed) one at a time in
// cell order, each when the last was handed out, and handed out in chunks of at most max_cells.
class RangeCentreStream : public CentreStream {
 public:
  bool next(std::vector<glm::dvec3>& out, size_t max_cells) final {
    out.clear();
    start_once();
    while (out_.done()) {
      if (next_range_ >= ranges()) return false;
      finalize(next_range_++);
    }
    out_.hand_out(out, max_cells);
    return true;
  }
  int64_t first_cell() const final { return out_.handed; }
  const std::vector<double>& volumes() const final { return out_.chunk_volumes; }

 protected:
  void start_once() {
    if (started_) return;
    started_ = true;
    start();
  }
  virtual void start() = 0;                // opens the files (once, before the first range)
  virtual size_t ranges() const = 0;       // valid after start()
  virtual void finalize(size_t range) = 0;  // out_ := the range's centres

  RangeOutput out_;

 private:
  bool started_ = false;
  size_t next_range_ = 0;
};

[[noreturn]] inline void fail_empty_cell(const std::filesystem::path& mesh_dir, int64_t cell, int64_t n_cells) {
  throw FoamError(mesh_dir.string() + ": cell " + std::to_string(cell) +
                  " has no faces (owner/neighbour never name it), expected every cell below " +
                  std::to_string(n_cells) + " to have faces");
}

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
