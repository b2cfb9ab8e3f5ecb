#include "cfdtiles/fd_io.hpp"

#include <unistd.h>

#include <cerrno>

namespace cfdtiles::fd_io {
namespace {

// Calls `op(done)` (one system call moving bytes from position `done` on) until `size` bytes
// are moved, it fails or (for reads) the file ends.
template <class Op>
IoResult transfer(size_t size, bool zero_is_full_disk, Op op) {
  IoResult r;
  while (r.bytes < size) {
    const ssize_t n = op(r.bytes);
    if (n < 0) {
      if (errno == EINTR) continue;
      r.error = errno;
      return r;
    }
    if (n == 0) {
      if (zero_is_full_disk) r.error = ENOSPC;
      return r;
    }
    r.bytes += static_cast<size_t>(n);
  }
  return r;
}

}  // namespace

IoResult write_full(int fd, const void* data, size_t size) {
  const auto* p = static_cast<const char*>(data);
  return transfer(size, true, [&](size_t done) { return ::write(fd, p + done, size - done); });
}

IoResult pwrite_full(int fd, const void* data, size_t size, uint64_t offset) {
  const auto* p = static_cast<const char*>(data);
  return transfer(size, true,
                  [&](size_t done) { return ::pwrite(fd, p + done, size - done, static_cast<off_t>(offset + done)); });
}

IoResult read_full(int fd, void* data, size_t size) {
  auto* p = static_cast<char*>(data);
  return transfer(size, false, [&](size_t done) { return ::read(fd, p + done, size - done); });
}

IoResult pread_full(int fd, void* data, size_t size, uint64_t offset) {
  auto* p = static_cast<char*>(data);
  return transfer(size, false,
                  [&](size_t done) { return ::pread(fd, p + done, size - done, static_cast<off_t>(offset + done)); });
}

IoResult read_some(int fd, void* data, size_t size) {
  for (;;) {
    const ssize_t n = ::read(fd, data, size);
    if (n >= 0) return IoResult{static_cast<size_t>(n), 0};
    if (errno != EINTR) return IoResult{0, errno};
  }
}

IoResult copy_some(int in_fd, int out_fd, size_t size) {
  for (;;) {
    const ssize_t n = ::copy_file_range(in_fd, nullptr, out_fd, nullptr, size, 0);
    if (n >= 0) return IoResult{static_cast<size_t>(n), 0};
    if (errno != EINTR) return IoResult{0, errno};
  }
}

}  // namespace cfdtiles::fd_io
