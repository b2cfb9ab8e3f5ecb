#pragma once
// ServeBody: the one body type of every response. It holds either bytes in memory (shared
// with the tile cache, so a cached tile is sent without a copy) or a slice of an open file
// that the session streams with pread in 64 KiB chunks (the pack, geometry, static files),
// so a Range request over a huge pack never loads the pack into memory.
#include <unistd.h>

#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace cfdtiles::server {

// An open read-only file descriptor, closed when the last owner goes away.
class FileHandle {
 public:
  explicit FileHandle(int fd) : fd_(fd) {}
  ~FileHandle() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileHandle(const FileHandle&) = delete;
  FileHandle& operator=(const FileHandle&) = delete;
  int fd() const { return fd_; }

 private:
  int fd_;
};

struct ServeBody {
  struct value_type {
    // Memory: `owner` keeps `data` alive (a std::string or std::vector<uint8_t>).
    std::shared_ptr<const void> owner;
    const uint8_t* data = nullptr;
    // File: bytes [offset, offset + size) of `file`.
    std::shared_ptr<const FileHandle> file;
    uint64_t offset = 0;
    uint64_t size = 0;

    static value_type bytes(std::shared_ptr<const std::vector<uint8_t>> v) {
      value_type b;
      b.data = v->data();
      b.size = v->size();
      b.owner = std::move(v);
      return b;
    }
    static value_type text(std::string s) {
      auto p = std::make_shared<const std::string>(std::move(s));
      value_type b;
      b.data = reinterpret_cast<const uint8_t*>(p->data());
      b.size = p->size();
      b.owner = std::move(p);
      return b;
    }
    static value_type file_slice(std::shared_ptr<const FileHandle> f, uint64_t off, uint64_t n) {
      value_type b;
      b.file = std::move(f);
      b.offset = off;
      b.size = n;
      return b;
    }
    // Narrows the body to [first, first + n) of what it holds (Range requests).
    void slice(uint64_t first, uint64_t n) {
      if (file)
        offset += first;
      else
        data += first;
      size = n;
    }
    void clear() { *this = value_type{}; }
  };

  // No reader or writer: responses are serialised by the session (session.cpp), which sends
  // memory as is and streams file slices in 64 KiB pread chunks.
};

}  // namespace cfdtiles::server
