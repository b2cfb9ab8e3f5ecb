#include "cell_table.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cerrno>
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

CellTable::~CellTable() {
  if (reserve_) ::munmap(reserve_, reserve_bytes_);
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
  // As in the point store: the map starts one page past a 2 MiB boundary, so that no fault maps
  // a whole 2 MiB page table entry at once.
  constexpr size_t kPmd = size_t{2} << 20, kSmall = 4096;
  reserve_bytes_ = bytes_ + kPmd + kSmall;
  reserve_ = ::mmap(nullptr, reserve_bytes_, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (reserve_ == MAP_FAILED) {
    reserve_ = nullptr;
    throw FoamError("cannot reserve address space for the cell table: " + std::string(std::strerror(errno)));
  }
  uintptr_t at = (reinterpret_cast<uintptr_t>(reserve_) + kPmd - 1) / kPmd * kPmd + kSmall;
  map_ = ::mmap(reinterpret_cast<void*>(at), bytes_, PROT_READ | PROT_WRITE, MAP_SHARED | MAP_FIXED, file_->fd(), 0);
  if (map_ == MAP_FAILED) {
    map_ = nullptr;
    throw FoamError("cannot mmap the cell table temp file: " + std::string(std::strerror(errno)));
  }
  data_ = static_cast<double*>(map_);
  touched_.assign((bytes_ / kBlock + 64) / 64, 0);
}

void CellTable::release_pages() {
  if (!map_) return;
  // A shared file mapping keeps what was written in the page cache: dropping the pages from
  // this process loses nothing.
  ::madvise(map_, bytes_, MADV_DONTNEED);
  ++releases_;
  std::fill(touched_.begin(), touched_.end(), 0);
  blocks_ = 0;
}

}  // namespace cfdtiles::foam
