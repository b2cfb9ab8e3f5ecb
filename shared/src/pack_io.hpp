#pragma once
// What the pack writer and reader share: whole-buffer pread/pwrite with EINTR retried, the
// error for a failed system call naming the file, and the textual form of a tile key.
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <system_error>
#include <vector>

#include "cfdtiles/pack.hpp"

namespace cfdtiles::pack_io {

inline constexpr uint64_t kHeaderSize = 64;

inline std::system_error io_failure(const std::string& what, const std::filesystem::path& file) {
  return std::system_error(errno, std::generic_category(), what + " " + file.string());
}

inline void pwrite_all(int fd, const void* data, size_t size, uint64_t offset, const std::filesystem::path& file) {
  const auto* p = static_cast<const uint8_t*>(data);
  while (size > 0) {
    const ssize_t n = ::pwrite(fd, p, size, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw io_failure("cannot write", file);
    p += n;
    size -= static_cast<size_t>(n);
    offset += static_cast<uint64_t>(n);
  }
}

// Reads exactly size bytes; false on error or end of file.
inline bool pread_all(int fd, void* data, size_t size, uint64_t offset) {
  auto* p = static_cast<uint8_t*>(data);
  while (size > 0) {
    const ssize_t n = ::pread(fd, p, size, static_cast<off_t>(offset));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    size -= static_cast<size_t>(n);
    offset += static_cast<uint64_t>(n);
  }
  return true;
}

inline std::span<const uint8_t> entry_bytes(std::span<const IndexEntry> entries) {
  return {reinterpret_cast<const uint8_t*>(entries.data()), entries.size() * sizeof(IndexEntry)};
}

std::string key_text(const TileKey& k);

}  // namespace cfdtiles::pack_io
