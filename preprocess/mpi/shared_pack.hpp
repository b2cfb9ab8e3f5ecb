#pragma once
// The dataset's tiles.pack written by every rank: each rank's tiles of a time go to a segment
// pack of its own (the serial PackWriter, in region order), then into the shared pack at the
// offset an exclusive scan of the segments' sizes gives, time after time, so the pack is the
// rank-ordered concatenation the serial build writes. Rank 0 gathers the index entries (their
// offsets moved with the frames) and, once every rank has written, finishes the pack with the
// serial PackWriter (index, headers, fsync): tiles.pack and tiles.idx are byte-identical to the
// serial build's. An --append build's segments follow the extended dataset's pack, whose index
// entries come first, as the serial build's PackWriter::Continue has them.
#include <cstdint>
#include <filesystem>
#include <optional>
#include <vector>

#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"

namespace cfdtiles::mpi {

class SharedPack {
 public:
  // The dataset an --append build extends: `dir` holds it (its tiles.idx is read at finish),
  // and rank 0 has copied its tiles.pack into the new temporary directory (take_over_dataset).
  struct Base {
    std::filesystem::path dir;
    const Manifest* manifest = nullptr;
  };
  // Collective; `dir` is the dataset's temporary directory (the same path on every rank). With
  // `base`, the pack goes on after the copied one's bytes, and finish() keeps its entries.
  explicit SharedPack(const std::filesystem::path& dir, std::optional<Base> base = std::nullopt);
  ~SharedPack();
  SharedPack(const SharedPack&) = delete;
  SharedPack& operator=(const SharedPack&) = delete;
  // Collective: copies this rank's finished segment (segment_dir/tiles.pack + tiles.idx) into
  // place. Returns the bytes this rank wrote.
  uint64_t append(const std::filesystem::path& segment_dir);
  // Collective; the pack's bytes (rank 0 writes the index and the headers).
  uint64_t finish();

 private:
  std::filesystem::path dir_, path_;
  std::optional<Base> base_;
  int fd_ = -1;
  uint64_t end_ = 64;  // the pack's bytes so far (same on every rank)
  std::vector<IndexEntry> entries_;  // rank 0
};

// A rank's manifest regions (ascending id) as bytes for the gather to rank 0, and back.
std::vector<uint8_t> encode_regions(const std::vector<Region>& regions);
void decode_regions(const uint8_t* data, size_t bytes, std::vector<Region>& out);

}  // namespace cfdtiles::mpi
