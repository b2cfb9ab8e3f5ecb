#pragma once
// Records grouped by cell range: the spill structure behind the bounded-memory centre
// computation. With one range everything stays in memory; with several, every range has a
// write buffer that is flushed to its own anonymous temp file, and take() reads one range back.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "cell_ranges.hpp"
#include "huge_pages.hpp"
#include "point_store.hpp"

namespace cfdtiles::foam {

template <class Rec>  // Rec refers to cells by their index local to the range (CellRanges::local)
class Buckets {
 public:
  Buckets(int64_t n_cells, int64_t cells_per_range, uint64_t buffer_bytes, const std::filesystem::path& temp_dir)
      : cells_{n_cells, std::max<int64_t>(1, cells_per_range)} {
    size_t ranges = std::max<size_t>(1, cells_.count());
    recs_.resize(ranges);
    if (ranges > 1) {
      buffer_recs_ = std::max<size_t>(1024, static_cast<size_t>(buffer_bytes / sizeof(Rec) / ranges));
      for (size_t r = 0; r < ranges; ++r) {
        files_.push_back(std::make_unique<TempFile>(temp_dir));
        recs_[r].reserve(buffer_recs_);  // full size now: growing ~100 buffers in turn fragments the heap
      }
    }
  }
  // Expected records in all (for one in-memory range: reserved up front, no regrowth).
  void reserve(uint64_t total) {
    if (files_.empty()) recs_[0].reserve(static_cast<size_t>(total));
  }
  size_t ranges() const { return recs_.size(); }
  const CellRanges& cells() const { return cells_; }
  void add(size_t r, const Rec& rec) {
    HugeVector<Rec>& v = recs_[r];
    v.push_back(rec);
    if (!files_.empty() && v.size() >= buffer_recs_) flush(r);
  }

  // Ends adding: flushes every write buffer and gives its memory back (with several ranges the
  // buffers would otherwise stay allocated, and resident, while the ranges are read back).
  void seal() {
    if (files_.empty()) return;
    for (size_t r = 0; r < recs_.size(); ++r) {
      flush(r);
      HugeVector<Rec>().swap(recs_[r]);
    }
  }

  // All records of range r, in the order they were added; the range's memory is released.
  HugeVector<Rec> take(size_t r) {
    HugeVector<Rec> out;
    if (files_.empty()) {
      out.swap(recs_[r]);
      return out;
    }
    flush(r);
    out.resize(static_cast<size_t>(files_[r]->size() / sizeof(Rec)));
    files_[r]->read_at(0, out.data(), out.size() * sizeof(Rec));
    files_[r].reset();
    return out;
  }

 private:
  void flush(size_t r) {
    HugeVector<Rec>& v = recs_[r];
    if (!v.empty()) files_[r]->append(v.data(), v.size() * sizeof(Rec));
    v.clear();
  }

  CellRanges cells_;
  size_t buffer_recs_ = 0;
  std::vector<HugeVector<Rec>> recs_;
  std::vector<std::unique_ptr<TempFile>> files_;
};

}  // namespace cfdtiles::foam
