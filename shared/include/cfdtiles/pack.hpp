#pragma once
// tiles.pack + tiles.idx (layout drawn in docs/dataset-format.md and in pack.cpp).
// PackWriter appends tiles (in any order, or ascending with constant memory, or after the
// tiles of an existing pack) and writes the sorted index at finish().
// PackReader validates both files at open (magic, version, sizes, checksum, entries
// inside the pack) and answers lookups; reading a tile uses pread.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <system_error>
#include <vector>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/tile_key.hpp"

namespace cfdtiles {

inline constexpr char kPackMagic[8] = {'C', 'F', 'D', 'T', 'P', 'A', 'C', 'K'};
inline constexpr char kIndexMagic[8] = {'C', 'F', 'D', 'T', 'I', 'D', 'X', '1'};
// Version 2 added predicted tiles (entry flag bit 1, tile_predict.hpp); version 1 datasets
// (no predicted tiles) are still read.
inline constexpr uint32_t kPackVersion = 2;
inline constexpr uint32_t kOldestPackVersion = 1;

#pragma pack(push, 1)
struct PackHeader {
  char magic[8];
  uint32_t version;
  uint32_t reserved0;
  uint64_t tile_count;
  uint64_t file_size;
  uint8_t reserved[32];
};
struct IndexHeader {
  char magic[8];
  uint32_t version;
  uint32_t entry_size;
  uint64_t entry_count;
  uint64_t pack_size;
  uint64_t entries_hash;  // XXH64 of all entry bytes
  uint8_t reserved[24];
};
struct IndexEntry {
  uint32_t region;
  uint16_t quantity;
  uint8_t lod;
  uint8_t encoding;  // Encoding
  uint32_t time;
  uint32_t flags;    // bit 0: byte-shuffled; bit 1: predicted (tile_predict.hpp)
  uint64_t offset;
  uint64_t stored_size;
  uint64_t raw_size;
  uint64_t hash;     // XXH64 of the stored bytes
  double min;
  double max;
  TileKey key() const { return TileKey{time, region, quantity, lod}; }
};
#pragma pack(pop)
static_assert(sizeof(PackHeader) == 64);
static_assert(sizeof(IndexHeader) == 64);
static_assert(sizeof(IndexEntry) == 64);

inline constexpr uint32_t kEntryShuffled = 1u;
inline constexpr uint32_t kEntryPredicted = 2u;

class PackWriter {
 public:
  // Key order of the tiles given to add(): `any` holds the entries in memory and sorts them
  // at finish(); `ascending` (the builder's) refuses a key not above the previous one and
  // writes the entries to tiles.idx as they come, so its memory does not grow with the
  // number of tiles (or of times).
  enum class Order { any, ascending };
  // Creates dir/tiles.pack and dir/tiles.idx. Write errors (disk full) throw
  // std::system_error naming the file.
  explicit PackWriter(const std::filesystem::path& dir, Order order = Order::any);
  // Continues dir/tiles.pack, a finished pack of `pack_bytes` bytes (a copy of a dataset's):
  // its header goes back to "unfinished", keep() takes its entries (in index order), then
  // add() appends new tiles after its last byte, in ascending order; tiles.idx is rewritten.
  struct Continue {
    uint64_t pack_bytes;
  };
  PackWriter(const std::filesystem::path& dir, Continue existing);
  ~PackWriter();
  PackWriter(const PackWriter&) = delete;
  PackWriter& operator=(const PackWriter&) = delete;
  // An entry of the continued pack, unchanged (its frame must lie inside that pack).
  void keep(const IndexEntry& entry);
  // Thread-safe; returns the entry written.
  IndexEntry add(const TileKey& key, Encoding e, const EncodedTile& tile);
  // Sorts entries (Order::any), writes the index, fsyncs both files. Returns pack bytes.
  uint64_t finish();

 private:
  struct Impl;
  Impl* impl_;
};

class PackReader {
 public:
  // Validates; on any problem returns nullopt and sets `error` to a message naming the file
  // and what is wrong (never throws on bad files).
  static std::optional<PackReader> open(const std::filesystem::path& dir, std::string& error);
  // The same checks without keeping the entries (memory independent of their number):
  // visit(entry) for each, in index order, once the entry checksum has been verified.
  // False + error on the first problem found (visit may already have seen some entries).
  static bool scan(const std::filesystem::path& dir, std::string& error,
                   const std::function<void(const IndexEntry&)>& visit);
  PackReader(PackReader&&) noexcept;
  PackReader& operator=(PackReader&&) noexcept;
  ~PackReader();

  const std::vector<IndexEntry>& entries() const { return entries_; }
  const IndexEntry* find(const TileKey& key) const;  // binary search; nullptr if absent
  // pread of the stored frame; std::errc::io_error on a short read.
  std::errc read(const IndexEntry& e, std::vector<uint8_t>& out) const;
  uint64_t pack_size() const { return pack_size_; }

 private:
  PackReader() = default;
  int fd_ = -1;
  uint64_t pack_size_ = 0;
  std::vector<IndexEntry> entries_;
};

}  // namespace cfdtiles
