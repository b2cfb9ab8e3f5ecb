#pragma once
// What the pack writer and reader share: whole-buffer pread/pwrite (cfdtiles/fd_io.hpp), the
// error for a failed system call naming the file, and the textual form of a tile key.
#include <cerrno>
#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <system_error>
#include <vector>

#include "cfdtiles/fd_io.hpp"
#include "cfdtiles/pack.hpp"

namespace cfdtiles::pack_io {

inline constexpr uint64_t kHeaderSize = 64;

inline std::system_error io_failure(const std::string& what, const std::filesystem::path& file) {
  return std::system_error(errno, std::generic_category(), what + " " + file.string());
}

inline void pwrite_all(int fd, const void* data, size_t size, uint64_t offset, const std::filesystem::path& file) {
  const fd_io::IoResult r = fd_io::pwrite_full(fd, data, size, offset);
  if (!r.ok()) throw std::system_error(r.error, std::generic_category(), "cannot write " + file.string());
}

// Reads exactly size bytes; false on error or end of file.
inline bool pread_all(int fd, void* data, size_t size, uint64_t offset) {
  const fd_io::IoResult r = fd_io::pread_full(fd, data, size, offset);
  return r.ok() && r.bytes == size;
}

inline std::span<const uint8_t> entry_bytes(std::span<const IndexEntry> entries) {
  return {reinterpret_cast<const uint8_t*>(entries.data()), entries.size() * sizeof(IndexEntry)};
}

std::string key_text(const TileKey& k);

}  // namespace cfdtiles::pack_io
