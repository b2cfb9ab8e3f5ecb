#pragma once
// Spill storage for the centre computation: anonymous temp files (unlinked at creation, so
// nothing is left behind even on a crash) and the point store, which keeps the points of one
// piece as contiguous doubles either in memory (when they fit a quarter of the memory budget)
// or in a temp file that is mmapped read-only, so the kernel pages it in and out as needed.
#include <cstdint>
#include <filesystem>
#include <glm/vec3.hpp>
#include <vector>

namespace cfdtiles::foam {

class TempFile {
 public:
  explicit TempFile(const std::filesystem::path& dir);
  ~TempFile();
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;
  void append(const void* data, size_t bytes);
  void read_at(uint64_t offset, void* dst, size_t bytes) const;
  uint64_t size() const { return size_; }
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
  uint64_t size_ = 0;
};

std::filesystem::path temp_dir_or_default(const std::filesystem::path& dir);

class PointStore {
 public:
  PointStore(const std::filesystem::path& points_file, uint64_t memory_budget, const std::filesystem::path& temp_dir);
  ~PointStore();
  PointStore(const PointStore&) = delete;
  PointStore& operator=(const PointStore&) = delete;
  const glm::dvec3* data() const { return data_; }
  size_t size() const { return n_; }
  bool mapped() const { return map_ != nullptr; }

 private:
  std::vector<glm::dvec3> memory_;
  void* map_ = nullptr;
  size_t map_bytes_ = 0;
  const glm::dvec3* data_ = nullptr;
  size_t n_ = 0;
};

}  // namespace cfdtiles::foam
