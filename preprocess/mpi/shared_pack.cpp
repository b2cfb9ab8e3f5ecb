#include "shared_pack.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>

#include "cfdtiles/tiler/append_base.hpp"
#include "comm.hpp"

namespace cfdtiles::mpi {
namespace fs = std::filesystem;
namespace {
constexpr uint64_t kHeader = 64;  // sizeof(PackHeader)
constexpr size_t kCopyChunk = size_t{4} << 20;

std::runtime_error io_error(const char* what, const fs::path& f) {
  return std::runtime_error(std::string(what) + " " + f.string() + ": " + std::strerror(errno));
}

void copy_range(int from, const fs::path& from_path, uint64_t at, uint64_t bytes, int to, const fs::path& to_path,
                uint64_t to_at) {
  std::vector<uint8_t> buf(std::min<uint64_t>(bytes, kCopyChunk));
  for (uint64_t done = 0; done < bytes;) {
    const size_t n = static_cast<size_t>(std::min<uint64_t>(bytes - done, buf.size()));
    for (size_t got = 0; got < n;) {
      const ssize_t r = ::pread(from, buf.data() + got, n - got, static_cast<off_t>(at + done + got));
      if (r <= 0) throw io_error(r == 0 ? "unexpected end of" : "cannot read", from_path);
      got += static_cast<size_t>(r);
    }
    for (size_t put = 0; put < n;) {
      const ssize_t w = ::pwrite(to, buf.data() + put, n - put, static_cast<off_t>(to_at + done + put));
      if (w < 0) throw io_error("cannot write", to_path);
      put += static_cast<size_t>(w);
    }
    done += n;
  }
}

template <class T>
void put(std::vector<uint8_t>& out, const T& v) {
  const size_t at = out.size();
  out.resize(at + sizeof v);
  std::memcpy(out.data() + at, &v, sizeof v);
}
template <class T>
void put_vec(std::vector<uint8_t>& out, const std::vector<T>& v) {
  put(out, static_cast<uint64_t>(v.size()));
  for (const T& x : v) put(out, x);
}

struct Reader {
  const uint8_t* p;
  const uint8_t* end;
  template <class T>
  T get() {
    if (static_cast<size_t>(end - p) < sizeof(T)) throw std::logic_error("decode_regions: truncated");
    T v;
    std::memcpy(&v, p, sizeof v);
    p += sizeof v;
    return v;
  }
  template <class T>
  std::vector<T> vec() {
    std::vector<T> v(get<uint64_t>());
    for (T& x : v) x = get<T>();
    return v;
  }
};

}  // namespace

SharedPack::SharedPack(const fs::path& dir, std::optional<Base> base)
    : dir_(dir), path_(dir / "tiles.pack"), base_(std::move(base)) {
  if (base_) end_ = base_->manifest->pack_bytes;
  collective([&] {
    if (!world().root()) return;
    // An unfinished header (zeros, as the PackWriter's): files of a failed build never validate.
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC | (base_ ? 0 : O_CREAT | O_TRUNC), 0644);
    if (fd_ < 0) throw io_error("cannot create", path_);
    const std::vector<uint8_t> zeros(kHeader, 0);
    if (::pwrite(fd_, zeros.data(), zeros.size(), 0) != static_cast<ssize_t>(zeros.size()))
      throw io_error("cannot write", path_);
  });
  collective([&] {
    if (fd_ >= 0) return;
    fd_ = ::open(path_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) throw io_error("cannot open", path_);
  });
}

SharedPack::~SharedPack() {
  if (fd_ >= 0) ::close(fd_);
}

uint64_t SharedPack::append(const fs::path& segment_dir) {
  const fs::path seg = segment_dir / "tiles.pack";
  uint64_t body = 0;
  std::vector<uint8_t> entries;
  uint64_t at = 0;
  collective([&] { body = fs::file_size(seg) - kHeader; });
  at = end_ + exclusive_scan(body);
  collective([&] {
    const int from = ::open(seg.c_str(), O_RDONLY | O_CLOEXEC);
    if (from < 0) throw io_error("cannot open", seg);
    try {
      copy_range(from, seg, kHeader, body, fd_, path_, at);
    } catch (...) {
      ::close(from);
      throw;
    }
    ::close(from);
    if (::fsync(fd_) != 0) throw io_error("cannot fsync", path_);
    std::string error;
    const bool ok = PackReader::scan(segment_dir, error, [&](const IndexEntry& e) {
      IndexEntry moved = e;
      moved.offset = e.offset - kHeader + at;
      put(entries, moved);
    });
    if (!ok) throw std::runtime_error("segment pack: " + error);
  });
  std::vector<uint64_t> sizes;
  const std::vector<uint8_t> all = gather(entries, sizes);
  if (world().root())
    for (size_t i = 0; i + sizeof(IndexEntry) <= all.size(); i += sizeof(IndexEntry)) {
      IndexEntry e;
      std::memcpy(&e, all.data() + i, sizeof e);
      entries_.push_back(e);
    }
  end_ += sum(body);
  return body;
}

uint64_t SharedPack::finish() {
  collective([&] {
    ::close(fd_);
    fd_ = -1;
  });
  collective([&] {
    if (!world().root()) return;
    fs::resize_file(path_, end_);  // the last segments may be empty
    PackWriter pack(dir_, PackWriter::Continue{end_});
    if (base_) build::keep_entries(base_->dir, *base_->manifest, pack);
    for (const IndexEntry& e : entries_) pack.keep(e);
    if (pack.finish() != end_) throw std::logic_error("shared pack: size mismatch");
  });
  return end_;
}

std::vector<uint8_t> encode_regions(const std::vector<Region>& regions) {
  std::vector<uint8_t> out;
  put(out, static_cast<uint64_t>(regions.size()));
  for (const Region& r : regions) {
    put(out, r.id);
    put(out, r.index);
    put(out, r.bounds);
    put(out, r.cells);
    put(out, static_cast<uint64_t>(r.tiles.size()));
    for (const RegionTiles& t : r.tiles) {
      put_vec(out, t.bytes);
      for (const auto* list : {&t.min, &t.max}) {
        put(out, static_cast<uint64_t>(list->size()));
        for (const auto& v : *list) put_vec(out, v);
      }
      put_vec(out, t.inferred);
    }
  }
  return out;
}

void decode_regions(const uint8_t* data, size_t bytes, std::vector<Region>& out) {
  Reader in{data, data + bytes};
  const auto n = in.get<uint64_t>();
  for (uint64_t i = 0; i < n; ++i) {
    Region r;
    r.id = in.get<int64_t>();
    r.index = in.get<std::array<int64_t, 3>>();
    r.bounds = in.get<Box>();
    r.cells = in.get<int64_t>();
    r.tiles.resize(in.get<uint64_t>());
    for (RegionTiles& t : r.tiles) {
      t.bytes = in.vec<uint64_t>();
      for (auto* list : {&t.min, &t.max}) {
        list->resize(in.get<uint64_t>());
        for (auto& v : *list) v = in.vec<double>();
      }
      t.inferred = in.vec<int64_t>();
    }
    out.push_back(std::move(r));
  }
}

}  // namespace cfdtiles::mpi
