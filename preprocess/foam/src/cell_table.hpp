#pragma once
// Per-cell rows of doubles for the gradient passes (centre, volume, field values, gradient
// sums, limiter state), read and updated at random by the faces. They stay in memory when they
// fit the byte cap; otherwise they live in an mmapped temp file and the 2 MiB blocks of it that
// were touched are counted and dropped past the cap, as the point store does with points
// (point_store.hpp): the resident set stays bounded for any face order, and a banded mesh
// touches few blocks at a time.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <vector>

#include "huge_pages.hpp"
#include "point_store.hpp"

namespace cfdtiles::foam {

class CellTable {
 public:
  CellTable(int64_t cells, size_t row_doubles, uint64_t memory_cap, const std::filesystem::path& temp_dir);
  CellTable(const CellTable&) = delete;
  CellTable& operator=(const CellTable&) = delete;

  // Filling, before any row() access: rows are appended in cell order, then finish_fill().
  void append_rows(const double* rows, size_t n);
  void finish_fill();

  double* row(int64_t cell) { return data_ + static_cast<size_t>(cell) * row_; }
  size_t row_doubles() const { return row_; }
  bool mapped() const { return static_cast<bool>(map_); }
  // Bytes of process memory the table may hold.
  uint64_t resident_bytes() const { return mapped() ? 2 * cap_blocks_ * kBlock : bytes_; }

  // Counts the blocks the row of `cell` lies on; drops all pages once past the cap.
  void touch(int64_t cell) {
    if (!map_) return;
    const uint64_t first = static_cast<uint64_t>(cell) * row_ * sizeof(double);
    mark(first / kBlock);
    mark((first + row_ * sizeof(double) - 1) / kBlock);
  }
  uint64_t releases() const { return releases_; }
  void release_pages();

 private:
  static constexpr uint64_t kBlock = uint64_t{2} << 20;
  void mark(uint64_t block) {
    uint64_t bit = uint64_t{1} << (block & 63);
    uint64_t& word = touched_[block >> 6];
    if (word & bit) return;
    word |= bit;
    if (++blocks_ > cap_blocks_) release_pages();
  }

  int64_t cells_;
  size_t row_;
  uint64_t bytes_;
  HugeVector<double> memory_;
  std::unique_ptr<TempFile> file_;
  size_t filled_ = 0;  // rows appended
  FileMap map_;
  double* data_ = nullptr;
  std::vector<uint64_t> touched_;
  uint64_t blocks_ = 0, cap_blocks_ = 0, releases_ = 0;
};

}  // namespace cfdtiles::foam
