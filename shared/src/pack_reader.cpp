// The validating reader of tiles.pack + tiles.idx (layout drawn in pack_writer.cpp and in
// docs/dataset-format.md). Never throws on bad files: every check names the file and the
// problem. The index is read in blocks, so scan() validates an index of any size in constant
// memory; open() keeps the entries for lookups.
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <optional>
#include <sstream>
#include <utility>

#include "cfdtiles/grid.hpp"
#include "cfdtiles/hash.hpp"
#include "pack_io.hpp"

namespace cfdtiles {

using pack_io::entry_bytes;
using pack_io::kHeaderSize;
using pack_io::pread_all;

namespace {

constexpr size_t kReadBlock = 4096;  // entries read at once

std::string describe(const IndexEntry& e, size_t i) {
  return "entry " + std::to_string(i) + " " + pack_io::key_text(e.key());
}

template <typename T>
bool all_zero(const T& field) {
  const auto* p = reinterpret_cast<const uint8_t*>(&field);
  return std::all_of(p, p + sizeof field, [](uint8_t b) { return b == 0; });
}

}  // namespace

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
std::string check_entry(const IndexEntry& e, size_t i, uint64_t pack_size, uint32_t version) {
  std::ostringstream s;
  const size_t elem = element_size(static_cast<Encoding>(e.encoding));
  if (elem == 0) {
    s << describe(e, i) << ": unknown encoding id " << int(e.encoding);
  } else if (e.lod > kMaxLod) {
    s << describe(e, i) << ": lod past the cap of " << kMaxLod;
  } else if ((e.flags & ~(version >= 2 ? kEntryShuffled | kEntryPredicted : kEntryShuffled)) != 0) {
    s << describe(e, i) << ": unknown flag bits 0x" << std::hex << e.flags;
  } else if ((e.flags & kEntryPredicted) && (e.lod == 0 || static_cast<Encoding>(e.encoding) == Encoding::u8)) {
    s << describe(e, i) << ": predicted, but only value tiles of LoD >= 1 can be";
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

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

// Validates the two headers and the sizes; then, block by block, hashes the entries (first
// pass) and checks and hands them to `visit` in order (second pass). `pack` receives the open
// tiles.pack descriptor and its size.
bool read_index(const std::filesystem::path& dir, std::string& error, Fd& pack, uint64_t& pack_size,
                const std::function<void(const IndexEntry&)>& visit) {
  const auto pack_path = dir / "tiles.pack", index_path = dir / "tiles.idx";
  auto fail = [&](const std::filesystem::path& file, const std::string& what) {
    error = file.string() + ": " + what;
    return false;
  };
  pack.fd = ::open(pack_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (pack.fd < 0) return fail(pack_path, std::string("cannot open: ") + std::strerror(errno));
  struct stat st {};
  if (::fstat(pack.fd, &st) != 0) return fail(pack_path, std::string("cannot stat: ") + std::strerror(errno));
  pack_size = static_cast<uint64_t>(st.st_size);
  PackHeader ph{};
  if (pack_size < kHeaderSize || !pread_all(pack.fd, &ph, sizeof ph, 0))
    return fail(pack_path, "file is " + std::to_string(pack_size) + " bytes, shorter than its 64-byte header");
  if (std::memcmp(ph.magic, kPackMagic, 8) != 0) return fail(pack_path, "not a cfdtiles pack (bad magic)");
  if (ph.version < kOldestPackVersion || ph.version > kPackVersion)
    return fail(pack_path, "format version " + std::to_string(ph.version) + ", this build reads versions " +
                               std::to_string(kOldestPackVersion) + " to " + std::to_string(kPackVersion) +
                               (ph.version > kPackVersion ? " (a newer cfdtiles wrote it)" : ""));
  if (!all_zero(ph.reserved0) || !all_zero(ph.reserved)) return fail(pack_path, "reserved header bytes are not 0");
  if (ph.file_size != pack_size)
    return fail(pack_path, "header says " + std::to_string(ph.file_size) + " bytes but the file has " +
                               std::to_string(pack_size) + " (truncated, or the build did not finish)");

  Fd idx;
  idx.fd = ::open(index_path.c_str(), O_RDONLY | O_CLOEXEC);
  if (idx.fd < 0) return fail(index_path, std::string("cannot open: ") + std::strerror(errno));
  if (::fstat(idx.fd, &st) != 0) return fail(index_path, std::string("cannot stat: ") + std::strerror(errno));
  const auto idx_size = static_cast<uint64_t>(st.st_size);
  IndexHeader ih{};
  if (idx_size < kHeaderSize || !pread_all(idx.fd, &ih, sizeof ih, 0))
    return fail(index_path, "file is " + std::to_string(idx_size) + " bytes, shorter than its 64-byte header");
  if (std::memcmp(ih.magic, kIndexMagic, 8) != 0) return fail(index_path, "not a cfdtiles index (bad magic)");
  if (ih.version != ph.version)
    return fail(index_path, "format version " + std::to_string(ih.version) + ", but tiles.pack has version " +
                                std::to_string(ph.version));
  if (ih.entry_size != sizeof(IndexEntry))
    return fail(index_path,
                "entry size " + std::to_string(ih.entry_size) + ", expected " + std::to_string(sizeof(IndexEntry)));
  if (!all_zero(ih.reserved)) return fail(index_path, "reserved header bytes are not 0");
  const uint64_t entry_area = idx_size - kHeaderSize;
  if (ih.entry_count > entry_area / sizeof(IndexEntry) || entry_area != ih.entry_count * sizeof(IndexEntry))
    return fail(index_path, "header says " + std::to_string(ih.entry_count) + " entries but the file holds " +
                                std::to_string(entry_area) + " bytes of entries");
  if (ih.pack_size != pack_size)
    return fail(index_path, "written for a tiles.pack of " + std::to_string(ih.pack_size) + " bytes, but " +
                                pack_path.string() + " has " + std::to_string(pack_size));
  if (ih.entry_count != ph.tile_count)
    return fail(index_path, std::to_string(ih.entry_count) + " entries but tiles.pack holds " +
                                std::to_string(ph.tile_count) + " tiles");

  std::vector<IndexEntry> block;
  // Calls each(first entry number, entries) for every block; false when a read fails.
  auto blocks = [&](const std::function<bool(uint64_t, std::span<const IndexEntry>)>& each) {
    for (uint64_t first = 0; first < ih.entry_count; first += kReadBlock) {
      block.resize(static_cast<size_t>(std::min<uint64_t>(kReadBlock, ih.entry_count - first)));
      if (!pread_all(idx.fd, block.data(), block.size() * sizeof(IndexEntry),
                     kHeaderSize + first * sizeof(IndexEntry)))
        return fail(index_path, std::string("cannot read the entries: ") + std::strerror(errno));
      if (!each(first, block)) return false;
    }
    return true;
  };
  Xxh64 hash;
  if (!blocks([&](uint64_t, std::span<const IndexEntry> es) {
        hash.update(entry_bytes(es));
        return true;
      }))
    return false;
  if (const uint64_t h = hash.digest(); h != ih.entries_hash) {
    std::ostringstream s;
    s << "entry checksum mismatch (header 0x" << std::hex << ih.entries_hash << ", entries hash to 0x" << h
      << "): the index is damaged";
    return fail(index_path, s.str());
  }
  std::optional<TileKey> prev;
  return blocks([&](uint64_t first, std::span<const IndexEntry> es) {
    for (size_t k = 0; k < es.size(); ++k) {
      const IndexEntry& e = es[k];
      const size_t i = static_cast<size_t>(first + k);
      if (std::string problem = check_entry(e, i, pack_size, ih.version); !problem.empty()) return fail(index_path, problem);
      const TileKey cur = e.key();
      if (prev && *prev == cur) return fail(index_path, describe(e, i) + ": duplicate of entry " + std::to_string(i - 1));
      if (prev && cur < *prev)
        return fail(index_path, describe(e, i) + ": out of (time, region, quantity, lod) order after entry " +
                                    std::to_string(i - 1));
      prev = cur;
      visit(e);
    }
    return true;
  });
}

}  // namespace

std::optional<PackReader> PackReader::open(const std::filesystem::path& dir, std::string& error) {
  PackReader r;
  Fd pack;
  try {
    if (!read_index(dir, error, pack, r.pack_size_, [&](const IndexEntry& e) { r.entries_.push_back(e); }))
      return std::nullopt;
  } catch (const std::bad_alloc&) {
    error = (dir / "tiles.idx").string() + ": not enough memory for its entries";
    return std::nullopt;
  }
  r.fd_ = std::exchange(pack.fd, -1);
  return std::optional<PackReader>(std::move(r));
}

bool PackReader::scan(const std::filesystem::path& dir, std::string& error,
                      const std::function<void(const IndexEntry&)>& visit) {
  Fd pack;
  uint64_t size = 0;
  return read_index(dir, error, pack, size, visit);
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
