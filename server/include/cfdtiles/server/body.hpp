#pragma once
// ServeBody: the one Beast body type of every response. It holds either bytes in memory
// (shared with the tile cache, so a cached tile is sent without a copy) or a slice of an
// open file that is streamed with pread in 64 KiB chunks (the pack, geometry, static files),
// so a Range request over a huge pack never loads the pack into memory.
#include <sys/types.h>
#include <unistd.h>

#include <boost/asio/buffer.hpp>
#include <boost/beast/core/error.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/optional.hpp>
#include <cstdint>
#include <memory>
#include <string>
#include <system_error>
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

  static std::uint64_t size(const value_type& v) { return v.size; }

  class writer {
   public:
    using const_buffers_type = boost::asio::const_buffer;

    template <bool isRequest, class Fields>
    writer(const boost::beast::http::header<isRequest, Fields>&, const value_type& b) : body_(b) {}

    void init(boost::beast::error_code& ec) { ec = {}; }

    boost::optional<std::pair<const_buffers_type, bool>> get(boost::beast::error_code& ec) {
      ec = {};
      if (done_ >= body_.size) return boost::none;
      if (!body_.file) {
        done_ = body_.size;
        return {{const_buffers_type(body_.data, body_.size), false}};
      }
      if (!chunk_) chunk_ = std::make_unique<uint8_t[]>(kChunk);
      const uint64_t want = std::min<uint64_t>(kChunk, body_.size - done_);
      const ssize_t got = ::pread(body_.file->fd(), chunk_.get(), want, static_cast<off_t>(body_.offset + done_));
      if (got <= 0) {
        // The file shrank or failed after the headers went out: the only honest thing left
        // is to abort the connection (the client sees a short body).
        ec = std::make_error_code(std::errc::io_error);
        return boost::none;
      }
      done_ += static_cast<uint64_t>(got);
      return {{const_buffers_type(chunk_.get(), static_cast<size_t>(got)), done_ < body_.size}};
    }

   private:
    static constexpr uint64_t kChunk = 64 * 1024;
    const value_type& body_;
    uint64_t done_ = 0;
    std::unique_ptr<uint8_t[]> chunk_;
  };
};

}  // namespace cfdtiles::server
