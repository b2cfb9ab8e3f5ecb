#pragma once
// A file descriptor with the error handling every stage needs: short writes retried, and
// every failure (ENOSPC, EFBIG, EIO, ...) thrown as std::system_error naming the file, so a
// full disk becomes a clear message and the temporary dataset is removed by its owner.
#include <cstdint>
#include <filesystem>
#include <span>

namespace cfdtiles::build {

class ScratchFile {
 public:
  enum class Mode { create, append, read };
  ScratchFile() = default;
  ScratchFile(const std::filesystem::path& path, Mode mode);
  ~ScratchFile();
  ScratchFile(ScratchFile&& o) noexcept;
  ScratchFile& operator=(ScratchFile&& o) noexcept;
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;

  bool is_open() const { return fd_ >= 0; }
  const std::filesystem::path& path() const { return path_; }
  void write(std::span<const uint8_t> bytes);                    // at the current position
  void pwrite(std::span<const uint8_t> bytes, uint64_t offset);  // thread-safe
  // Reads up to out.size() bytes at the current position; returns the count (0 at the end).
  size_t read(std::span<uint8_t> out);
  void pread(std::span<uint8_t> out, uint64_t offset) const;  // exact; thread-safe
  void fsync();
  void close();

 private:
  int fd_ = -1;
  std::filesystem::path path_;
};

// Throws std::system_error for `err` naming `what` and `path`.
[[noreturn]] void throw_file_error(int err, const char* what, const std::filesystem::path& path);

}  // namespace cfdtiles::build
