#include "cfdtiles/accuracy/tile_cache.hpp"

#include <stdexcept>
#include <string>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/tile_decode.hpp"

namespace cfdtiles::accuracy {
namespace {
std::string describe(const TileKey& k) {
  return "tile (time " + std::to_string(k.time) + ", region " + std::to_string(k.region) + ", quantity " +
         std::to_string(k.quantity) + ", lod " + std::to_string(k.lod) + ")";
}
}  // namespace

DecodedTile TileCache::get(const TileKey& key) {
  if (auto it = entries_.find(key); it != entries_.end()) {
    ++hits_;
    lru_.splice(lru_.begin(), lru_, it->second.lru);
    return it->second.tile;
  }
  ++misses_;
  const IndexEntry* e = pack_.find(key);
  if (!e) return nullptr;
  auto values = std::make_shared<std::vector<float>>();
  const DecodeResult r = decode_values(pack_, manifest_, *e, *values);
  if (!r.ok()) throw std::runtime_error("tiles.pack: " + describe(key) + " does not decode: " + r.check);
  const uint64_t size = values->size() * sizeof(float);
  while (!lru_.empty() && bytes_ + size > cap_) {
    auto victim = entries_.find(lru_.back());
    bytes_ -= victim->second.tile->size() * sizeof(float);
    entries_.erase(victim);
    lru_.pop_back();
  }
  lru_.push_front(key);
  DecodedTile tile = std::move(values);
  entries_.emplace(key, Entry{tile, lru_.begin()});
  bytes_ += size;
  peak_ = std::max(peak_, bytes_);
  return tile;
}

}  // namespace cfdtiles::accuracy
