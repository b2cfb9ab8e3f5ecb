#pragma once
// Decoded tiles of a dataset, loaded on demand and kept in an LRU with a byte cap, so the
// accuracy tool's memory does not grow with the dataset. Tiles in use by a caller stay
// alive (shared_ptr) even if evicted, so the cap can be exceeded by the tiles of one cell.
#include <cstdint>
#include <list>
#include <memory>
#include <unordered_map>
#include <vector>

#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "cfdtiles/tile_key.hpp"

namespace cfdtiles::accuracy {

using DecodedTile = std::shared_ptr<const std::vector<float>>;

class TileCache {
 public:
  TileCache(const PackReader& pack, const Manifest& manifest, uint64_t byte_cap)
      : pack_(pack), manifest_(manifest), cap_(byte_cap) {}
  // The decoded tile (dequantised floats), nullptr when the pack has no such tile.
  // Throws std::runtime_error naming the tile when its bytes do not decode.
  DecodedTile get(const TileKey& key);

  uint64_t hits() const { return hits_; }
  uint64_t misses() const { return misses_; }
  uint64_t peak_bytes() const { return peak_; }

 private:
  struct Entry {
    DecodedTile tile;
    std::list<TileKey>::iterator lru;
  };
  const PackReader& pack_;
  const Manifest& manifest_;
  uint64_t cap_;
  uint64_t bytes_ = 0, peak_ = 0, hits_ = 0, misses_ = 0;
  std::list<TileKey> lru_;  // front = most recent
  std::unordered_map<TileKey, Entry, TileKeyHash> entries_;
};

}  // namespace cfdtiles::accuracy
