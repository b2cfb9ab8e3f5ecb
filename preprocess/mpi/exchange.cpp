#include "exchange.hpp"

#include <fcntl.h>
#include <mpi.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <stdexcept>
#include <string>

#include "comm.hpp"

namespace cfdtiles::mpi {
namespace {

std::runtime_error io_error(const char* what, const std::filesystem::path& f) {
  return std::runtime_error(std::string(what) + " " + f.string() + ": " + std::strerror(errno));
}

// Walks a rank's list of ranges: the next `n` bytes, read into or written from a buffer.
class Cursor {
 public:
  explicit Cursor(const std::vector<FileRange>& ranges) : ranges_(ranges) {}
  uint64_t total() const {
    uint64_t t = 0;
    for (const auto& r : ranges_) t += r.bytes;
    return t;
  }
  void read(uint8_t* out, uint64_t n) {
    move(n, [&](int fd, const FileRange& r, uint64_t at, uint64_t len) {
      for (uint64_t done = 0; done < len;) {
        const ssize_t got = ::pread(fd, out + done, len - done, static_cast<off_t>(r.offset + at + done));
        if (got <= 0) throw io_error(got == 0 ? "unexpected end of" : "cannot read", r.file);
        done += static_cast<uint64_t>(got);
      }
      out += len;
    }, O_RDONLY);
  }
  void write(const uint8_t* in, uint64_t n) {
    move(n, [&](int fd, const FileRange& r, uint64_t at, uint64_t len) {
      for (uint64_t done = 0; done < len;) {
        const ssize_t put = ::pwrite(fd, in + done, len - done, static_cast<off_t>(r.offset + at + done));
        if (put < 0) throw io_error("cannot write", r.file);
        done += static_cast<uint64_t>(put);
      }
      in += len;
    }, O_WRONLY | O_CREAT);
  }
  ~Cursor() { close_fd(); }

 private:
  template <class Fn>
  void move(uint64_t n, Fn&& fn, int flags) {
    while (n > 0) {
      const FileRange& r = ranges_.at(index_);
      const uint64_t len = std::min(n, r.bytes - at_);
      if (len > 0) {
        if (fd_ < 0) {
          fd_ = ::open(r.file.c_str(), flags | O_CLOEXEC, 0644);
          if (fd_ < 0) throw io_error("cannot open", r.file);
        }
        fn(fd_, r, at_, len);
        at_ += len;
        n -= len;
      }
      if (at_ == r.bytes) {
        close_fd();
        ++index_;
        at_ = 0;
      }
    }
  }
  void close_fd() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  const std::vector<FileRange>& ranges_;
  size_t index_ = 0;
  uint64_t at_ = 0;
  int fd_ = -1;
};

}  // namespace

ExchangeStats exchange_ranges(const std::vector<std::vector<FileRange>>& send,
                              const std::vector<std::vector<FileRange>>& recv, uint64_t round_bytes) {
  const auto start = std::chrono::steady_clock::now();
  const World w = world();
  const auto n = static_cast<size_t>(w.size);
  if (send.size() != n || recv.size() != n) throw std::logic_error("exchange_ranges: one list per rank");
  if (!send[static_cast<size_t>(w.rank)].empty()) throw std::logic_error("exchange_ranges: a rank sends to itself");
  // An int count per peer and an int displacement over all peers.
  const uint64_t cap = std::clamp<uint64_t>(round_bytes, 4096, (uint64_t{1} << 31) / (n + 1));
  std::vector<Cursor> out, in;
  out.reserve(n);  // no relocation: a Cursor owns an open file
  in.reserve(n);
  std::vector<uint64_t> left_out(n), left_in(n);
  ExchangeStats stats;
  int64_t my_rounds = 0;
  for (size_t r = 0; r < n; ++r) {
    out.emplace_back(send[r]);
    in.emplace_back(recv[r]);
    left_out[r] = out.back().total();
    left_in[r] = in.back().total();
    stats.sent += left_out[r];
    stats.received += left_in[r];
    my_rounds = std::max<int64_t>(my_rounds, static_cast<int64_t>((std::max(left_out[r], left_in[r]) + cap - 1) / cap));
  }
  const int64_t rounds = idle_max(my_rounds);
  std::vector<int> scount(n), sdispl(n), rcount(n), rdispl(n);
  std::vector<uint8_t> sbuf, rbuf;
  for (int64_t round = 0; round < rounds; ++round) {
    fault_point("exchange");
    size_t stotal = 0, rtotal = 0;
    for (size_t r = 0; r < n; ++r) {
      scount[r] = static_cast<int>(std::min(cap, left_out[r]));
      rcount[r] = static_cast<int>(std::min(cap, left_in[r]));
      sdispl[r] = static_cast<int>(stotal);
      rdispl[r] = static_cast<int>(rtotal);
      stotal += static_cast<size_t>(scount[r]);
      rtotal += static_cast<size_t>(rcount[r]);
    }
    sbuf.resize(stotal);
    rbuf.resize(rtotal);
    for (size_t r = 0; r < n; ++r) {
      out[r].read(sbuf.data() + sdispl[r], static_cast<uint64_t>(scount[r]));
      left_out[r] -= static_cast<uint64_t>(scount[r]);
    }
    MPI_Alltoallv(sbuf.data(), scount.data(), sdispl.data(), MPI_BYTE, rbuf.data(), rcount.data(), rdispl.data(),
                  MPI_BYTE, MPI_COMM_WORLD);
    for (size_t r = 0; r < n; ++r) {
      in[r].write(rbuf.data() + rdispl[r], static_cast<uint64_t>(rcount[r]));
      left_in[r] -= static_cast<uint64_t>(rcount[r]);
    }
  }
  stats.rounds = static_cast<int>(rounds);
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

ExchangeStats copy_ranges(const std::vector<std::vector<FileRange>>& send,
                          const std::vector<std::vector<FileRange>>& from,
                          const std::vector<std::vector<FileRange>>& recv) {
  const auto start = std::chrono::steady_clock::now();
  if (from.size() != recv.size()) throw std::logic_error("copy_ranges: one list of sources per list of places");
  ExchangeStats stats;
  for (const auto& ranges : send)
    for (const FileRange& f : ranges) stats.sent += f.bytes;
  std::vector<uint8_t> buf(1 << 20);
  for (size_t r = 0; r < recv.size(); ++r) {
    Cursor in(from[r]), out(recv[r]);
    uint64_t left = in.total();
    if (left != out.total()) throw std::logic_error("copy_ranges: sources and places differ in size");
    stats.received += left;
    while (left > 0) {
      const uint64_t n = std::min<uint64_t>(left, buf.size());
      in.read(buf.data(), n);
      out.write(buf.data(), n);
      left -= n;
    }
  }
  stats.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return stats;
}

}  // namespace cfdtiles::mpi
