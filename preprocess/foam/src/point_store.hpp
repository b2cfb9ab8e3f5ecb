#pragma once
// Spill storage for the centre computation: anonymous temp files (unlinked at creation, so
// nothing is left behind even on a crash) and the point store, which keeps the points of one
// piece as contiguous doubles either in memory (when they fit a quarter of the memory budget)
// or in a temp file that is mmapped read-only. Pages of the map that were touched count in RSS
// until they are dropped, so users report the labels they use with touch(): once the pages
// touched since the last drop exceed budget/8 they are all dropped (MADV_DONTNEED), which keeps
// RSS bounded even for boundary faces, whose points lie all over the file. Pages are counted in
// aligned 2 MiB blocks: a read fault maps the cached pages around it too, and a recent kernel
// maps the whole large folio the page lies in (up to 2 MiB, aligned in the file; smaller
// blocks let the map pass its cap: docs/performance.md, "Figures behind design choices").
#include <cstdint>
#include <filesystem>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

#include "huge_pages.hpp"

namespace cfdtiles::foam {

class TempFile {
 public:
  explicit TempFile(const std::filesystem::path& dir);
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  void append(const void* data, size_t bytes);
  void read_at(uint64_t offset, void* dst, size_t bytes) const;
  void clear();  // back to empty
  uint64_t size() const { return size_; }
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  uint64_t size_ = 0;
};

std::filesystem::path temp_dir_or_default(const std::filesystem::path& dir);

// A shared mapping of the first `bytes` of a file, placed one page past a 2 MiB boundary so
// that no fault maps a PMD (a whole 2 MiB page table entry) at once; a fault may still map the
// whole large folio around the page, which is why the users count 2 MiB blocks of the file.
// Nothing is mapped until map(); the mapping ends with the object.
class FileMap {
 public:
  FileMap() = default;
  ~FileMap();
  FileMap(const FileMap&) = delete;
  FileMap& operator=(const FileMap&) = delete;
  // Throws FoamError "cannot reserve address space for the <what>: ..." or "cannot mmap the
  // <file>: ...".
  void map(int fd, size_t bytes, bool writable, const std::string& what, const std::string& file);
  void* data() const { return map_; }
  explicit operator bool() const { return map_ != nullptr; }
  // Drops the pages from this process: a shared file mapping keeps what was written in the
  // page cache, so this loses nothing and a later access is a minor fault.
  void drop_pages() const;

 private:
  void* reserve_ = nullptr;  // the address space the map lies in
  size_t reserve_bytes_ = 0;
  void* map_ = nullptr;
  size_t bytes_ = 0;
};

class PointStore {
 public:
  PointStore(const std::filesystem::path& points_file, uint64_t memory_budget, const std::filesystem::path& temp_dir);
  PointStore(const PointStore&) = delete;
  PointStore& operator=(const PointStore&) = delete;
  const glm::dvec3* data() const { return data_; }
  size_t size() const { return n_; }
  bool mapped() const { return static_cast<bool>(map_); }
  // Bytes of process memory the points may hold: all of them in memory, else twice the page
  // cap (a point may straddle two pages; only the first is counted).
  uint64_t resident_bytes() const { return mapped() ? 2 * page_cap_ * kBlock : memory_.size() * sizeof(glm::dvec3); }
  // Counts the map pages that labels[0..n) lie on; drops them all once over the cap.
  void touch(const int64_t* labels, size_t n) {
    if (!map_) return;
    for (size_t i = 0; i < n; ++i) {
      uint64_t page = static_cast<uint64_t>(labels[i]) * sizeof(glm::dvec3) / kBlock;
      uint64_t bit = uint64_t{1} << (page & 63);
      uint64_t& word = touched_[page >> 6];
      if (word & bit) continue;
      word |= bit;
      if (++pages_ > page_cap_) release_pages();
    }
  }
  // How many times the pages were dropped (a caller can tell whether touches it made since
  // are all still counted).
  uint64_t releases() const { return releases_; }
  // Drops the touched pages of the map from this process (they stay in the page cache, so a
  // later access is a minor fault); no-op when in memory.
  void release_pages();

 private:
  static constexpr uint64_t kBlock = uint64_t{2} << 20;  // the largest folio with 4 KiB pages
  HugeVector<glm::dvec3> memory_;                        // huge pages: 34 MB of points in ~17 faults, not 8,000
  std::vector<uint64_t> touched_;                        // one bit per block of the map
  uint64_t pages_ = 0;                                   // bits set in touched_ (blocks)
  uint64_t page_cap_ = 0;
  uint64_t releases_ = 0;
  FileMap map_;
  const glm::dvec3* data_ = nullptr;
  size_t n_ = 0;
};

}  // namespace cfdtiles::foam
