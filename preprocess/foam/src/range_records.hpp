#pragma once
// Records grouped by cell range, in memory up to a byte cap: past it, the ranges that are
// needed last (the highest) are flushed to their own anonymous temp file. The ordered centre
// stream takes the ranges in increasing order while it is still adding to the higher ones, so
// with a banded mesh nothing is ever written; a mesh whose faces jump far ahead spills only
// the far ranges. take(r) returns the file part and then the memory part: the order of the
// extends.
#include <algorithm>
#include <cstdint>
#include <memory>
#include <vector>

#include "huge_pages.hpp"
#include "point_store.hpp"

namespace cfdtiles::foam {

template <class Rec>
class RangeRecords {
 public:
  // `expected` records per range: a range's buffer starts at that capacity (growing a vector
  // of hundreds of thousands of records costs a fresh set of page faults per doubling).
  RangeRecords(size_t ranges, uint64_t cap_bytes, size_t expected, std::filesystem::path temp_dir)
      : mem_(ranges),
        files_(ranges),
        cap_(std::max<uint64_t>(cap_bytes / sizeof(Rec), 64)),
        expected_(std::min<uint64_t>(expected, cap_)),
        temp_dir_(std::move(temp_dir)) {}

  // Room for n more records at the end of range r; returns where they go. The pointer stays
  // valid until the next extend(r), take(r) or settle(): the caller makes room in every range
  // it needs first, then fills them (from any thread, each slot once), then calls settle().
  Rec* extend(size_t r, size_t n) {
    HugeVector<Rec>& v = mem_[r];
    if (v.capacity() == 0) {
      if (!pool_.empty()) {
        v.swap(pool_.back());
        pool_.pop_back();
      } else {
        v.reserve(std::max<size_t>(expected_, n));
      }
    }
    const size_t old = v.size();
    v.resize(old + n);  // not initialised (huge_pages.hpp): the caller fills every slot
    held_ += n;
    return v.data() + old;
  }
  // Spills once the records in memory pass the cap (so by at most one batch of extends).
  void settle() {
    if (held_ > cap_) spill();
  }

  // All records of range r in the order they were added, into `out` (its capacity is kept:
  // the caller recycles one vector for every range). The range's memory goes to the pool.
  void take(size_t r, HugeVector<Rec>& out) {
    out.clear();
    held_ -= mem_[r].size();
    if (files_[r]) {
      out.resize(static_cast<size_t>(files_[r]->size() / sizeof(Rec)));
      files_[r]->read_at(0, out.data(), out.size() * sizeof(Rec));
      files_[r].reset();
      out.insert(out.end(), mem_[r].begin(), mem_[r].end());
      mem_[r].clear();
    } else {
      out.swap(mem_[r]);  // no copy: the caller's old buffer (empty) takes its place
    }
    // The emptied buffer serves a later range: its pages are faulted in already.
    if (pool_.size() < 2 && mem_[r].capacity() > 0) pool_.push_back(std::move(mem_[r]));
    HugeVector<Rec>().swap(mem_[r]);
  }

 private:
  // Flushes the highest ranges until half the cap is free.
  void spill() {
    for (size_t r = mem_.size(); r-- > 0 && held_ > cap_ / 2;) {
      if (mem_[r].empty()) continue;
      if (!files_[r]) files_[r] = std::make_unique<TempFile>(temp_dir_);
      files_[r]->append(mem_[r].data(), mem_[r].size() * sizeof(Rec));
      held_ -= mem_[r].size();
      HugeVector<Rec>().swap(mem_[r]);
    }
  }

  std::vector<HugeVector<Rec>> mem_;
  std::vector<std::unique_ptr<TempFile>> files_;
  std::vector<HugeVector<Rec>> pool_;
  uint64_t cap_;  // records
  uint64_t expected_;
  uint64_t held_ = 0;  // records in memory
  std::filesystem::path temp_dir_;
};

}  // namespace cfdtiles::foam
