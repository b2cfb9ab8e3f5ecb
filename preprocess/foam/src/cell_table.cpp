#include "cell_table.hpp"

#include <algorithm>
#include <cstring>
#include <string>

#include "cfdtiles/foam/case.hpp"

namespace cfdtiles::foam {

CellTable::CellTable(int64_t cells, size_t row_doubles, uint64_t memory_cap, const std::filesystem::path& temp_dir)
    : cells_(cells), row_(row_doubles), bytes_(static_cast<uint64_t>(cells) * row_doubles * sizeof(double)) {
  if (bytes_ <= memory_cap) {
    memory_.resize(static_cast<size_t>(cells) * row_);
    data_ = memory_.data();
    return;
  }
  file_ = std::make_unique<TempFile>(temp_dir);
  // Each counted block may have the next one mapped with it (a row straddling two): half the cap.
  cap_blocks_ = std::max<uint64_t>(memory_cap / 2 / kBlock, 4);
}

void CellTable::append_rows(const double* rows, size_t n) {
  if (!file_) {
    std::memcpy(data_ + filled_ * row_, rows, n * row_ * sizeof(double));
  } else {
    file_->append(rows, n * row_ * sizeof(double));
  }
  filled_ += n;
}

void CellTable::finish_fill() {
  if (filled_ != static_cast<size_t>(cells_))
    throw FoamError("cell table: " + std::to_string(filled_) + " rows filled for " + std::to_string(cells_) + " cells");
  if (!file_ || bytes_ == 0) return;
  map_.map(file_->fd(), static_cast<size_t>(bytes_), true, "cell table", "cell table temp file");
  data_ = static_cast<double*>(map_.data());
  touched_.assign((bytes_ / kBlock + 64) / 64, 0);
}

void CellTable::release_pages() {
  if (!map_) return;
  map_.drop_pages();  // what was written stays in the page cache
  ++releases_;
  std::fill(touched_.begin(), touched_.end(), 0);
  blocks_ = 0;
}

}  // namespace cfdtiles::foam
