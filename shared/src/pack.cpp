// tiles.pack and tiles.idx: writer and validating reader (docs/dataset-format.md).
//
//   tiles.pack                                   tiles.idx
//   +--------------------------------+ 0         +--------------------------------+ 0
//   | PackHeader (64 B)              |           | IndexHeader (64 B)             |
//   |   magic "CFDTPACK"   8         |           |   magic "CFDTIDX1"   8         |
//   |   version (1)        4         |           |   version (1)        4         |
//   |   reserved           4         |           |   entry_size (64)    4         |
//   |   tile_count         8  <------+-- equal --+-  entry_count        8         |
//   |   file_size          8  <------+-- equal --+-  pack_size          8         |
//   |   reserved          32         |           |   entries_hash       8  XXH64 of all entries
//   +--------------------------------+ 64        |   reserved          24         |
//   | zstd frame of tile A           | <----+    +--------------------------------+ 64
//   +--------------------------------+      |    | IndexEntry 0 (64 B)            |
//   | zstd frame of tile B           | <-+  |    |   region 4, quantity 2, lod 1, |
//   +--------------------------------+   |  |    |   encoding 1, time 4, flags 4  |
//   | ...  (in the order add() ran)  |   |  +----+-  offset 8, stored_size 8     |
//   +--------------------------------+   |       |   raw_size 8, hash 8 (ETag)    |
//                              file_size |       |   min 8, max 8 (f64)           |
//                                        |       +--------------------------------+ 128
//                                        +-------+- IndexEntry 1 ...              |
//                                                +--------------------------------+
//                                                  sorted by (time, region, quantity, lod),
//                                                  no duplicates; 64 + 64*entry_count bytes
//
// The pack is written front to back while tiles arrive (several builder threads at once);
// the index is written once, sorted, at finish(). The pack header's tile_count/file_size
// stay 0 until finish(), so a pack left behind by a crashed build never validates.
#include "cfdtiles/pack.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cstddef>
#include <cstring>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <unordered_set>
#include <utility>

#include "cfdtiles/grid.hpp"
#include "cfdtiles/hash.hpp"

namespace cfdtiles {

static_assert(std::endian::native == std::endian::little, "the headers and entries are memcpy'd little-endian");
static_assert(sizeof(TileKey) <= sizeof(IndexEntry));
static_assert(offsetof(IndexEntry, offset) == 16 && offsetof(IndexEntry, hash) == 40 && offsetof(IndexEntry, max) == 56,
              "IndexEntry must match the table in docs/dataset-format.md");
static_assert(offsetof(IndexHeader, entries_hash) == 32 && offsetof(PackHeader, file_size) == 24);

namespace {

constexpr uint64_t kHeaderSize = 64;

std::system_error io_failure(const std::string& what, const std::filesystem::path& file) {
  return std::system_error(errno, std::generic_category(), what + " " + file.string());
}

void pwrite_all(int fd, const void* data, size_t size, uint64_t offset, const std::filesystem::path& file) {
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
bool pread_all(int fd, void* data, size_t size, uint64_t offset) {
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

void fsync_or_throw(int fd, const std::filesystem::path& file) {
  if (::fsync(fd) != 0) throw io_failure("cannot fsync", file);
}

std::span<const uint8_t> entry_bytes(const std::vector<IndexEntry>& entries) {
  return {reinterpret_cast<const uint8_t*>(entries.data()), entries.size() * sizeof(IndexEntry)};
}

std::string key_text(const TileKey& k) {
  std::ostringstream s;
  s << "(time " << k.time << ", region " << k.region << ", quantity " << k.quantity << ", lod " << int(k.lod) << ")";
  return s.str();
}

std::string describe(const IndexEntry& e, size_t i) { return "entry " + std::to_string(i) + " " + key_text(e.key()); }

template <typename T>
bool all_zero(const T& field) {
  const auto* p = reinterpret_cast<const uint8_t*>(&field);
  return std::all_of(p, p + sizeof field, [](uint8_t b) { return b == 0; });
}

PackHeader make_pack_header(uint64_t tile_count, uint64_t file_size) {
  PackHeader h{};
  std::memcpy(h.magic, kPackMagic, 8);
  h.version = kPackVersion;
  h.tile_count = tile_count;
  h.file_size = file_size;
  return h;
}

}  // namespace

// Writer --------------------------------------------------------------------------------------

struct PackWriter::Impl {
  std::filesystem::path dir, pack_path, index_path;
  int pack_fd = -1;
  std::mutex mutex;  // guards everything below
  uint64_t next_offset = kHeaderSize;
  std::vector<IndexEntry> entries;
  std::unordered_set<TileKey, TileKeyHash> keys;
  bool finished = false;
  bool failed = false;
};

PackWriter::PackWriter(const std::filesystem::path& dir) : impl_(new Impl) {
  impl_->dir = dir;
  impl_->pack_path = dir / "tiles.pack";
  impl_->index_path = dir / "tiles.idx";
  impl_->pack_fd = ::open(impl_->pack_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (impl_->pack_fd < 0) {
    const auto err = io_failure("cannot create", impl_->pack_path);
    delete impl_;
    throw err;
  }
  const PackHeader unfinished = make_pack_header(0, 0);
  try {
    pwrite_all(impl_->pack_fd, &unfinished, sizeof unfinished, 0, impl_->pack_path);
  } catch (...) {
    ::close(impl_->pack_fd);
    delete impl_;
    throw;
  }
}

PackWriter::~PackWriter() {
  if (impl_->pack_fd >= 0) ::close(impl_->pack_fd);
  delete impl_;
}

IndexEntry PackWriter::add(const TileKey& key, Encoding e, const EncodedTile& tile) {
  const size_t elem = element_size(e);
  if (elem == 0) throw std::invalid_argument("pack: unknown encoding id " + std::to_string(int(e)));
  if (tile.bytes.empty()) throw std::invalid_argument("pack: a tile must hold one zstd frame, got 0 bytes");
  if (tile.raw_size % elem != 0) throw std::invalid_argument("pack: raw size is not a whole number of elements");
  if (key.lod > kMaxLod) throw std::invalid_argument("pack: lod " + std::to_string(key.lod) + " past kMaxLod");

  IndexEntry entry{};
  entry.region = key.region;
  entry.quantity = key.quantity;
  entry.lod = key.lod;
  entry.encoding = static_cast<uint8_t>(e);
  entry.time = key.time;
  entry.flags = tile.shuffled ? kEntryShuffled : 0u;
  entry.stored_size = tile.bytes.size();
  entry.raw_size = tile.raw_size;
  entry.hash = xxh64(tile.bytes);
  entry.min = tile.min;
  entry.max = tile.max;
  {
    // Only the offset is reserved under the lock; the (large) write runs unlocked.
    std::lock_guard lock(impl_->mutex);
    if (impl_->finished) throw std::logic_error("pack: add() after finish()");
    if (!impl_->keys.insert(key).second) throw std::invalid_argument("pack: duplicate tile " + key_text(key));
    entry.offset = impl_->next_offset;
    impl_->next_offset += entry.stored_size;
    impl_->entries.push_back(entry);
  }
  try {
    pwrite_all(impl_->pack_fd, tile.bytes.data(), tile.bytes.size(), entry.offset, impl_->pack_path);
  } catch (...) {
    std::lock_guard lock(impl_->mutex);
    impl_->failed = true;  // finish() must not publish an index over a hole
    throw;
  }
  return entry;
}

uint64_t PackWriter::finish() {
  std::lock_guard lock(impl_->mutex);
  if (impl_->finished) throw std::logic_error("pack: finish() called twice");
  if (impl_->failed)
    throw std::runtime_error("pack: a tile write failed earlier; " + impl_->pack_path.string() + " is incomplete");
  impl_->finished = true;
  auto& entries = impl_->entries;
  std::sort(entries.begin(), entries.end(), [](const IndexEntry& a, const IndexEntry& b) { return a.key() < b.key(); });

  IndexHeader ih{};
  std::memcpy(ih.magic, kIndexMagic, 8);
  ih.version = kPackVersion;
  ih.entry_size = sizeof(IndexEntry);
  ih.entry_count = entries.size();
  ih.pack_size = impl_->next_offset;
  ih.entries_hash = xxh64(entry_bytes(entries));

  const int idx_fd = ::open(impl_->index_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (idx_fd < 0) throw io_failure("cannot create", impl_->index_path);
  try {
    pwrite_all(idx_fd, &ih, sizeof ih, 0, impl_->index_path);
    const auto bytes = entry_bytes(entries);
    pwrite_all(idx_fd, bytes.data(), bytes.size(), kHeaderSize, impl_->index_path);
    fsync_or_throw(idx_fd, impl_->index_path);
  } catch (...) {
    ::close(idx_fd);
    throw;
  }
  ::close(idx_fd);

  // The pack header goes last: only now does the pack claim to be complete.
  const PackHeader ph = make_pack_header(entries.size(), impl_->next_offset);
  pwrite_all(impl_->pack_fd, &ph, sizeof ph, 0, impl_->pack_path);
  fsync_or_throw(impl_->pack_fd, impl_->pack_path);
  ::close(impl_->pack_fd);
  impl_->pack_fd = -1;

  // Make the new directory entries durable too.
  if (const int dir_fd = ::open(impl_->dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
  return impl_->next_offset;
}

// Reader --------------------------------------------------------------------------------------

PackReader::PackReader(PackReader&& o) noexcept
    : fd_(std::exchange(o.fd_, -1)), pack_size_(o.pack_size_), entries_(std::move(o.entries_)) {}

PackReader& PackReader::operator=(PackReader&& o) noexcept {
  std::swap(fd_, o.fd_);
  std::swap(pack_size_, o.pack_size_);
  std::swap(entries_, o.entries_);
  return *this;
}

PackReader::~PackReader() {
  if (fd_ >= 0) ::close(fd_);
}

namespace {

// Every check on one entry that does not need its neighbours; empty when the entry is sound.
std::string check_entry(const IndexEntry& e, size_t i, uint64_t pack_size) {
  std::ostringstream s;
  const size_t elem = element_size(static_cast<Encoding>(e.encoding));
  if (elem == 0) {
    s << describe(e, i) << ": unknown encoding id " << int(e.encoding);
  } else if (e.lod > kMaxLod) {
    s << describe(e, i) << ": lod past the cap of " << kMaxLod;
  } else if ((e.flags & ~kEntryShuffled) != 0) {
    s << describe(e, i) << ": unknown flag bits 0x" << std::hex << e.flags;
  } else if (e.stored_size == 0 || e.offset < kHeaderSize || e.offset > pack_size ||
             e.stored_size > pack_size - e.offset) {
    s << describe(e, i) << ": bytes [" << e.offset << ", +" << e.stored_size << ") lie outside the tile area [64, "
      << pack_size << ") of tiles.pack";
  } else if (e.raw_size % elem != 0) {
    s << describe(e, i) << ": raw size " << e.raw_size << " is not a whole number of " << elem << "-byte elements";
  } else if (!(e.min <= e.max)) {
    s << describe(e, i) << ": min " << e.min << " is not <= max " << e.max;
  }
  return s.str();
}

}  // namespace

std::optional<PackReader> PackReader::open(const std::filesystem::path& dir, std::string& error) {
  const auto pack_path = dir / "tiles.pack", index_path = dir / "tiles.idx";
  auto fail = [&](const std::filesystem::path& file, const std::string& what) {
    error = file.string() + ": " + what;
    return std::nullopt;
  };
  PackReader r;
  r.fd_ = ::open(pack_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (r.fd_ < 0) return fail(pack_path, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(r.fd_, &st) != 0) return fail(pack_path, std::string("cannot stat: ") + std::strerror(errno));
  r.pack_size_ = static_cast<uint64_t>(st.st_size);
  PackHeader ph{};
  if (r.pack_size_ < kHeaderSize || !pread_all(r.fd_, &ph, sizeof ph, 0))
    return fail(pack_path, "file is " + std::to_string(r.pack_size_) + " bytes, shorter than its 64-byte header");
  if (std::memcmp(ph.magic, kPackMagic, 8) != 0) return fail(pack_path, "not a cfdtiles pack (bad magic)");
  if (ph.version != kPackVersion)
    return fail(pack_path, "format version " + std::to_string(ph.version) + ", this build reads version " +
                               std::to_string(kPackVersion));
  if (!all_zero(ph.reserved0) || !all_zero(ph.reserved)) return fail(pack_path, "reserved header bytes are not 0");
  if (ph.file_size != r.pack_size_)
    return fail(pack_path, "header says " + std::to_string(ph.file_size) + " bytes but the file has " +
                               std::to_string(r.pack_size_) + " (truncated, or the build did not finish)");

  const int idx_fd = ::open(index_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (idx_fd < 0) return fail(index_path, std::string("cannot open: ") + std::strerror(errno));
  struct IdxCloser {
    int fd;
    ~IdxCloser() { ::close(fd); }
  } closer{idx_fd};
  if (::fstat(idx_fd, &st) != 0) return fail(index_path, std::string("cannot stat: ") + std::strerror(errno));
  const auto idx_size = static_cast<uint64_t>(st.st_size);
  IndexHeader ih{};
  if (idx_size < kHeaderSize || !pread_all(idx_fd, &ih, sizeof ih, 0))
    return fail(index_path, "file is " + std::to_string(idx_size) + " bytes, shorter than its 64-byte header");
  if (std::memcmp(ih.magic, kIndexMagic, 8) != 0) return fail(index_path, "not a cfdtiles index (bad magic)");
  if (ih.version != kPackVersion)
    return fail(index_path, "format version " + std::to_string(ih.version) + ", this build reads version " +
                                std::to_string(kPackVersion));
  if (ih.entry_size != sizeof(IndexEntry))
    return fail(index_path,
                "entry size " + std::to_string(ih.entry_size) + ", expected " + std::to_string(sizeof(IndexEntry)));
  if (!all_zero(ih.reserved)) return fail(index_path, "reserved header bytes are not 0");
  const uint64_t entry_area = idx_size - kHeaderSize;
  if (ih.entry_count > entry_area / sizeof(IndexEntry) || entry_area != ih.entry_count * sizeof(IndexEntry))
    return fail(index_path, "header says " + std::to_string(ih.entry_count) + " entries but the file holds " +
                                std::to_string(entry_area) + " bytes of entries");
  if (ih.pack_size != r.pack_size_)
    return fail(index_path, "written for a tiles.pack of " + std::to_string(ih.pack_size) + " bytes, but " +
                                pack_path.string() + " has " + std::to_string(r.pack_size_));
  if (ih.entry_count != ph.tile_count)
    return fail(index_path, std::to_string(ih.entry_count) + " entries but tiles.pack holds " +
                                std::to_string(ph.tile_count) + " tiles");
  try {
    r.entries_.resize(ih.entry_count);
  } catch (const std::bad_alloc&) {
    return fail(index_path, "not enough memory for " + std::to_string(ih.entry_count) + " entries");
  }
  if (!pread_all(idx_fd, r.entries_.data(), entry_area, kHeaderSize))
    return fail(index_path, std::string("cannot read the entries: ") + std::strerror(errno));
  if (const uint64_t h = xxh64(entry_bytes(r.entries_)); h != ih.entries_hash) {
    std::ostringstream s;
    s << "entry checksum mismatch (header 0x" << std::hex << ih.entries_hash << ", entries hash to 0x" << h
      << "): the index is damaged";
    return fail(index_path, s.str());
  }
  for (size_t i = 0; i < r.entries_.size(); ++i) {
    const IndexEntry& e = r.entries_[i];
    if (std::string problem = check_entry(e, i, r.pack_size_); !problem.empty()) return fail(index_path, problem);
    if (i > 0) {
      const TileKey prev = r.entries_[i - 1].key(), cur = e.key();
      if (prev == cur) return fail(index_path, describe(e, i) + ": duplicate of entry " + std::to_string(i - 1));
      if (cur < prev)
        return fail(index_path, describe(e, i) + ": out of (time, region, quantity, lod) order after entry " +
                                    std::to_string(i - 1));
    }
  }
  return std::optional<PackReader>(std::move(r));
}

const IndexEntry* PackReader::find(const TileKey& key) const {
  auto it = std::lower_bound(entries_.begin(), entries_.end(), key,
                             [](const IndexEntry& e, const TileKey& k) { return e.key() < k; });
  return it != entries_.end() && it->key() == key ? &*it : nullptr;
}

std::errc PackReader::read(const IndexEntry& e, std::vector<uint8_t>& out) const {
  if (fd_ < 0 || e.offset > pack_size_ || e.stored_size > pack_size_ - e.offset) return std::errc::invalid_argument;
  try {
    out.resize(e.stored_size);
  } catch (const std::bad_alloc&) {
    return std::errc::not_enough_memory;
  }
  return pread_all(fd_, out.data(), out.size(), e.offset) ? std::errc{} : std::errc::io_error;
}

}  // namespace cfdtiles
