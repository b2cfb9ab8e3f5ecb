#pragma once
// LRU cache of tile bytes with a byte budget (--cache). Sharded by key hash so threads
// rarely wait on the same mutex; each shard evicts its least recently used tiles once it
// holds more than budget/shards bytes. Values are shared, so an evicted tile that is still
// being sent stays alive until its response is written.
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <unordered_map>
#include <vector>

#include "cfdtiles/tile_key.hpp"

namespace cfdtiles::server {

struct CacheKey {
  uint64_t dataset = 0;  // Dataset::uid (unique per load)
  TileKey tile;
  bool raw = false;  // decoded (?format=raw) rather than stored bytes
  bool operator==(const CacheKey&) const = default;
};

struct CacheKeyHash {
  size_t operator()(const CacheKey& k) const noexcept {
    return TileKeyHash{}(k.tile) ^ (static_cast<size_t>(k.dataset) * 0x100000001B3ull) ^ (k.raw ? 0x5bd1e995u : 0u);
  }
};

using SharedBytes = std::shared_ptr<const std::vector<uint8_t>>;

class TileCache {
 public:
  explicit TileCache(uint64_t budget_bytes, size_t shards = 16);
  SharedBytes get(const CacheKey& key);
  // Inserts (or refreshes) a value; a value bigger than a shard's budget is not kept.
  void put(const CacheKey& key, SharedBytes value);
  uint64_t bytes() const;
  uint64_t entries() const;
  uint64_t budget() const { return budget_; }
  std::string prometheus_text() const;

 private:
  // Bookkeeping per entry (list node, map node, control block), counted against the budget
  // so a budget also bounds memory when tiles are tiny.
  static constexpr uint64_t kOverhead = 160;
  struct Shard {
    mutable std::mutex mu;
    std::list<std::pair<CacheKey, SharedBytes>> lru;  // front = most recent
    std::unordered_map<CacheKey, std::list<std::pair<CacheKey, SharedBytes>>::iterator, CacheKeyHash> map;
    uint64_t bytes = 0;
  };
  Shard& shard_of(const CacheKey& key);
  uint64_t budget_;
  uint64_t shard_budget_;
  std::vector<std::unique_ptr<Shard>> shards_;
};

}  // namespace cfdtiles::server
