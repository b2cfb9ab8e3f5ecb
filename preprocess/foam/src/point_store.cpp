#include "point_store.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <string>

#include "cfdtiles/fd_io.hpp"
#include "cfdtiles/foam/case.hpp"
#include "mesh_files.hpp"

namespace cfdtiles::foam {

std::filesystem::path temp_dir_or_default(const std::filesystem::path& dir) {
  return dir.empty() ? std::filesystem::temp_directory_path() : dir;
}

TempFile::TempFile(const std::filesystem::path& dir) {
  std::string pattern = (temp_dir_or_default(dir) / "cfdtiles-foam-XXXXXX").string();
  fd_ = ::mkostemp(pattern.data(), O_CLOEXEC);
  if (fd_ < 0) throw FoamError("cannot create a temp file in " + dir.string() + ": " + std::strerror(errno));
  ::unlink(pattern.c_str());
}

TempFile::~TempFile() {
  if (fd_ >= 0) ::close(fd_);
}

void TempFile::append(const void* data, size_t bytes) {
  const fd_io::IoResult r = fd_io::pwrite_full(fd_, data, bytes, size_);
  size_ += r.bytes;
  if (!r.ok()) throw FoamError(std::string("writing a temp file failed (disk full?): ") + std::strerror(r.error));
}

void TempFile::clear() {
  if (::ftruncate(fd_, 0) != 0) throw FoamError(std::string("truncating a temp file failed: ") + std::strerror(errno));
  size_ = 0;
}

void TempFile::read_at(uint64_t offset, void* dst, size_t bytes) const {
  const fd_io::IoResult r = fd_io::pread_full(fd_, dst, bytes, offset);
  if (!r.ok() || r.bytes != bytes) throw FoamError("reading a temp file failed");
}

PointStore::PointStore(const std::filesystem::path& points_file, uint64_t memory_budget,
                       const std::filesystem::path& temp_dir) {
  ListFile file(points_file, Elem::vector, {"vectorField"}, "points");
  ListReader& list = file.list();
  n_ = static_cast<size_t>(list.size());
  const uint64_t bytes = static_cast<uint64_t>(n_) * sizeof(glm::dvec3);
  constexpr size_t kChunk = 1 << 16;
  if (bytes <= memory_budget / 4) {
    memory_.resize(n_);
    for (size_t done = 0; done < n_; done += kChunk) {
      size_t m = std::min(kChunk, n_ - done);
      list.read_scalars(&memory_[done].x, m);
    }
    list.finish();
    data_ = memory_.data();
    return;
  }
  TempFile spill(temp_dir);
  std::vector<glm::dvec3> chunk(kChunk);
  for (size_t done = 0; done < n_; done += kChunk) {
    size_t m = std::min(kChunk, n_ - done);
    list.read_scalars(&chunk[0].x, m);
    spill.append(chunk.data(), m * sizeof(glm::dvec3));
  }
  list.finish();
  if (bytes == 0) return;
  map_.map(spill.fd(), bytes, false, "points spill file", "points spill file");
  touched_.assign((bytes / kBlock + 64) / 64, 0);
  page_cap_ = std::max<uint64_t>(memory_budget / 8 / kBlock, 8);
  data_ = static_cast<const glm::dvec3*>(map_.data());
}

void PointStore::release_pages() {
  if (!map_) return;
  map_.drop_pages();
  ++releases_;
  std::fill(touched_.begin(), touched_.end(), 0);
  pages_ = 0;
}

void FileMap::map(int fd, size_t bytes, bool writable, const std::string& what, const std::string& file) {
  constexpr size_t kPmd = size_t{2} << 20, kSmall = 4096;
  reserve_bytes_ = bytes + kPmd + kSmall;
  reserve_ = ::mmap(nullptr, reserve_bytes_, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS | MAP_NORESERVE, -1, 0);
  if (reserve_ == MAP_FAILED) {
    reserve_ = nullptr;
    throw FoamError("cannot reserve address space for the " + what + ": " + std::string(std::strerror(errno)));
  }
  uintptr_t at = (reinterpret_cast<uintptr_t>(reserve_) + kPmd - 1) / kPmd * kPmd + kSmall;
  map_ = ::mmap(reinterpret_cast<void*>(at), bytes, writable ? PROT_READ | PROT_WRITE : PROT_READ, MAP_SHARED | MAP_FIXED,
                fd, 0);
  if (map_ == MAP_FAILED) {
    map_ = nullptr;
    throw FoamError("cannot mmap the " + file + ": " + std::string(std::strerror(errno)));
  }
  bytes_ = bytes;
}

void FileMap::drop_pages() const {
  if (map_) ::madvise(map_, bytes_, MADV_DONTNEED);
}

FileMap::~FileMap() {
  if (reserve_) ::munmap(reserve_, reserve_bytes_);  // covers map_
}

}  // namespace cfdtiles::foam
