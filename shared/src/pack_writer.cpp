// tiles.pack and tiles.idx: writer and validating reader (docs/dataset-format.md).
//
//   tiles.pack                                   tiles.idx
//   +--------------------------------+ 0         +--------------------------------+ 0
//   | PackHeader (64 B)              |           | IndexHeader (64 B)             |
//   |   magic "CFDTPACK"   8         |           |   magic "CFDTIDX1"   8         |
//   |   version (2)        4         |           |   version (2)        4         |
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
//                                                  entry flags: 1 = byte-shuffled, 2 = predicted (tile_predict.hpp)
//
// The pack is written front to back while tiles arrive (several builder threads at once).
// The index is written sorted: with Order::any all at once at finish(); with
// Order::ascending (the builder's: keys arrive in index order) in blocks as the entries
// come, hashed as they are written. The index header (count, hash) and the pack header's
// tile_count/file_size stay 0 until finish(), so files left behind by a crashed build never
// validate. Continuing a pack (appending times) starts from a copy of a finished pack: its
// header is set back to 0, its entries are kept as they are, new frames go after its end.
#include "cfdtiles/pack.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstddef>
#include <cstring>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <unordered_set>

#include "cfdtiles/grid.hpp"
#include "cfdtiles/hash.hpp"
#include "pack_io.hpp"

namespace cfdtiles {

static_assert(std::endian::native == std::endian::little, "the headers and entries are memcpy'd little-endian");
static_assert(sizeof(TileKey) <= sizeof(IndexEntry));
static_assert(offsetof(IndexEntry, offset) == 16 && offsetof(IndexEntry, hash) == 40 && offsetof(IndexEntry, max) == 56,
              "IndexEntry must match the table in docs/dataset-format.md");
static_assert(offsetof(IndexHeader, entries_hash) == 32 && offsetof(PackHeader, file_size) == 24);

using pack_io::entry_bytes;
using pack_io::io_failure;
using pack_io::kHeaderSize;
using pack_io::pwrite_all;

std::string pack_io::key_text(const TileKey& k) {
  std::ostringstream s;
  s << "(time " << k.time << ", region " << k.region << ", quantity " << k.quantity << ", lod " << int(k.lod) << ")";
  return s.str();
}

namespace {

constexpr size_t kEntryBlock = 1024;  // entries written to tiles.idx at once (Order::ascending)

void fsync_or_throw(int fd, const std::filesystem::path& file) {
  if (::fsync(fd) != 0) throw io_failure("cannot fsync", file);
}

PackHeader make_pack_header(uint64_t tile_count, uint64_t file_size) {
  PackHeader h{};
  std::memcpy(h.magic, kPackMagic, 8);
  h.version = kPackVersion;
  h.tile_count = tile_count;
  h.file_size = file_size;
  return h;
}

int open_or_throw(const std::filesystem::path& file, int flags) {
  const int fd = ::open(file.c_str(), flags | O_CLOEXEC, 0644);
  if (fd < 0) throw io_failure(flags & O_CREAT ? "cannot create" : "cannot open", file);
  return fd;
}

}  // namespace

struct PackWriter::Impl {
  std::filesystem::path dir, pack_path, index_path;
  Order order = Order::any;
  int pack_fd = -1, index_fd = -1;
  uint64_t kept_limit = 0;  // a continued pack's size: kept frames lie below it; 0 when not continuing
  std::mutex mutex;         // guards everything below
  uint64_t next_offset = kHeaderSize;
  bool finished = false;
  bool failed = false;
  // Order::any: every entry until finish(), and the keys seen (duplicates are refused at add()).
  std::vector<IndexEntry> entries;
  std::unordered_set<TileKey, TileKeyHash> keys;
  // Order::ascending: entries not yet written, how many are, the hash of those, the last key.
  std::vector<IndexEntry> pending;
  uint64_t written = 0;
  Xxh64 hash;
  std::optional<TileKey> last;

  ~Impl() {
    if (pack_fd >= 0) ::close(pack_fd);
    if (index_fd >= 0) ::close(index_fd);
  }

  void open_index() {
    index_fd = open_or_throw(index_path, O_WRONLY | O_CREAT | O_TRUNC);
    const IndexHeader unfinished{};
    pwrite_all(index_fd, &unfinished, sizeof unfinished, 0, index_path);
  }

  void flush_pending() {
    const auto bytes = entry_bytes(pending);
    pwrite_all(index_fd, bytes.data(), bytes.size(), kHeaderSize + written * sizeof(IndexEntry), index_path);
    hash.update(bytes);
    written += pending.size();
    pending.clear();
  }

  // Under the mutex: refuses a repeated or (ascending) out-of-order key, then records the entry.
  void record(const IndexEntry& entry) {
    const TileKey key = entry.key();
    if (order == Order::any) {
      if (!keys.insert(key).second) throw std::invalid_argument("pack: duplicate tile " + pack_io::key_text(key));
      entries.push_back(entry);
      return;
    }
    if (last && !(*last < key))
      throw std::invalid_argument(*last == key ? "pack: duplicate tile " + pack_io::key_text(key)
                                               : "pack: tile " + pack_io::key_text(key) + " comes after " +
                                                     pack_io::key_text(*last) + "; this writer needs ascending keys");
    last = key;
    pending.push_back(entry);
    if (pending.size() == kEntryBlock) flush_pending();
  }
};

PackWriter::PackWriter(const std::filesystem::path& dir, Order order) : impl_(new Impl) {
  try {
    impl_->dir = dir;
    impl_->order = order;
    impl_->pack_path = dir / "tiles.pack";
    impl_->index_path = dir / "tiles.idx";
    impl_->pack_fd = open_or_throw(impl_->pack_path, O_WRONLY | O_CREAT | O_TRUNC);
    const PackHeader unfinished = make_pack_header(0, 0);
    pwrite_all(impl_->pack_fd, &unfinished, sizeof unfinished, 0, impl_->pack_path);
    impl_->open_index();
  } catch (...) {
    delete impl_;
    throw;
  }
}

PackWriter::PackWriter(const std::filesystem::path& dir, Continue existing) : impl_(new Impl) {
  try {
    impl_->dir = dir;
    impl_->order = Order::ascending;
    impl_->pack_path = dir / "tiles.pack";
    impl_->index_path = dir / "tiles.idx";
    impl_->pack_fd = open_or_throw(impl_->pack_path, O_WRONLY);
    struct stat st {};
    if (::fstat(impl_->pack_fd, &st) != 0) throw io_failure("cannot stat", impl_->pack_path);
    if (existing.pack_bytes < kHeaderSize || static_cast<uint64_t>(st.st_size) != existing.pack_bytes)
      throw std::runtime_error(impl_->pack_path.string() + ": " + std::to_string(st.st_size) +
                               " bytes, expected the continued pack's " + std::to_string(existing.pack_bytes));
    const PackHeader unfinished = make_pack_header(0, 0);
    pwrite_all(impl_->pack_fd, &unfinished, sizeof unfinished, 0, impl_->pack_path);
    impl_->kept_limit = existing.pack_bytes;
    impl_->next_offset = existing.pack_bytes;
    impl_->open_index();
  } catch (...) {
    delete impl_;
    throw;
  }
}

PackWriter::~PackWriter() { delete impl_; }

void PackWriter::keep(const IndexEntry& entry) {
  std::lock_guard lock(impl_->mutex);
  if (impl_->finished) throw std::logic_error("pack: keep() after finish()");
  if (impl_->kept_limit == 0) throw std::logic_error("pack: keep() on a pack that is not continued");
  if (entry.offset < kHeaderSize || entry.offset > impl_->kept_limit ||
      entry.stored_size > impl_->kept_limit - entry.offset)
    throw std::invalid_argument("pack: kept tile " + pack_io::key_text(entry.key()) +
                                " lies outside the continued pack");
  impl_->record(entry);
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
  if (tile.predicted && (key.lod == 0 || e == Encoding::u8))
    throw std::invalid_argument("pack: only value tiles of LoD >= 1 can be predicted");
  entry.flags = (tile.shuffled ? kEntryShuffled : 0u) | (tile.predicted ? kEntryPredicted : 0u);
  entry.stored_size = tile.bytes.size();
  entry.raw_size = tile.raw_size;
  entry.hash = xxh64(tile.bytes);
  entry.min = tile.min;
  entry.max = tile.max;
  {
    // Only the offset is reserved under the lock; the (large) write runs unlocked.
    std::lock_guard lock(impl_->mutex);
    if (impl_->finished) throw std::logic_error("pack: add() after finish()");
    entry.offset = impl_->next_offset;
    impl_->record(entry);
    impl_->next_offset += entry.stored_size;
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
  Impl& w = *impl_;
  if (w.finished) throw std::logic_error("pack: finish() called twice");
  if (w.failed) throw std::runtime_error("pack: a tile write failed earlier; " + w.pack_path.string() + " is incomplete");
  w.finished = true;
  IndexHeader ih{};
  std::memcpy(ih.magic, kIndexMagic, 8);
  ih.version = kPackVersion;
  ih.entry_size = sizeof(IndexEntry);
  ih.pack_size = w.next_offset;
  if (w.order == Order::any) {
    std::sort(w.entries.begin(), w.entries.end(),
              [](const IndexEntry& a, const IndexEntry& b) { return a.key() < b.key(); });
    w.pending = std::move(w.entries);
  }
  w.flush_pending();
  ih.entry_count = w.written;
  ih.entries_hash = w.hash.digest();
  pwrite_all(w.index_fd, &ih, sizeof ih, 0, w.index_path);
  fsync_or_throw(w.index_fd, w.index_path);
  ::close(w.index_fd);
  w.index_fd = -1;

  // The pack header goes last: only now does the pack claim to be complete.
  const PackHeader ph = make_pack_header(w.written, w.next_offset);
  pwrite_all(w.pack_fd, &ph, sizeof ph, 0, w.pack_path);
  fsync_or_throw(w.pack_fd, w.pack_path);
  ::close(w.pack_fd);
  w.pack_fd = -1;

  // Make the new directory entries durable too.
  if (const int dir_fd = ::open(w.dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC); dir_fd >= 0) {
    ::fsync(dir_fd);
    ::close(dir_fd);
  }
  return w.next_offset;
}

}  // namespace cfdtiles
