#pragma once
// Whole-buffer reads and writes on file descriptors, with EINTR retried: the one place that
// loops over short transfers. They return what happened instead of throwing, so that each
// caller words the error for its own file (pack, scratch file, temp file, OpenFOAM file).
#include <sys/types.h>

#include <cstddef>
#include <cstdint>

namespace cfdtiles::fd_io {

struct IoResult {
  size_t bytes = 0;  // moved before the end of the file or the error
  int error = 0;     // errno of the call that failed; 0 when none did
  bool ok() const { return error == 0; }
};

// Writes all `size` bytes; a write(2) that moves nothing counts as ENOSPC.
IoResult write_full(int fd, const void* data, size_t size);
IoResult pwrite_full(int fd, const void* data, size_t size, uint64_t offset);

// Reads until `size` bytes or the end of the file (then bytes < size with error 0).
IoResult read_full(int fd, void* data, size_t size);
IoResult pread_full(int fd, void* data, size_t size, uint64_t offset);

// One read(2) of at most `size` bytes (0 at the end of the file), for callers that consume
// what comes.
IoResult read_some(int fd, void* data, size_t size);

// One copy_file_range(2) of at most `size` bytes from the current offsets (0 at the end of
// the input), for callers that report progress between blocks.
IoResult copy_some(int in_fd, int out_fd, size_t size);

}  // namespace cfdtiles::fd_io
