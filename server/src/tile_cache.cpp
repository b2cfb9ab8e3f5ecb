#include "cfdtiles/server/tile_cache.hpp"

namespace cfdtiles::server {

TileCache::TileCache(uint64_t budget_bytes, size_t shards)
    : budget_(budget_bytes), shard_budget_(budget_bytes / (shards ? shards : 1)) {
  shards_.resize(shards ? shards : 1);
  for (auto& s : shards_) s = std::make_unique<Shard>();
}

TileCache::Shard& TileCache::shard_of(const CacheKey& key) {
  // The map uses the low bits of the same hash; mix before picking the shard.
  const size_t h = CacheKeyHash{}(key);
  return *shards_[(h >> 17 ^ h) % shards_.size()];
}

SharedBytes TileCache::get(const CacheKey& key) {
  Shard& s = shard_of(key);
  std::lock_guard lock(s.mu);
  auto it = s.map.find(key);
  if (it == s.map.end()) return nullptr;
  s.lru.splice(s.lru.begin(), s.lru, it->second);
  return it->second->second;
}

void TileCache::put(const CacheKey& key, SharedBytes value) {
  if (!value) return;
  const uint64_t cost = value->size() + kOverhead;
  if (cost > shard_budget_) return;
  Shard& s = shard_of(key);
  std::lock_guard lock(s.mu);
  auto it = s.map.find(key);
  if (it != s.map.end()) {
    s.bytes -= it->second->second->size() + kOverhead;
    s.lru.erase(it->second);
    s.map.erase(it);
  }
  s.lru.emplace_front(key, std::move(value));
  s.map.emplace(key, s.lru.begin());
  s.bytes += cost;
  while (s.bytes > shard_budget_ && !s.lru.empty()) {
    auto& victim = s.lru.back();
    s.bytes -= victim.second->size() + kOverhead;
    s.map.erase(victim.first);
    s.lru.pop_back();
  }
}

uint64_t TileCache::bytes() const {
  uint64_t total = 0;
  for (const auto& s : shards_) {
    std::lock_guard lock(s->mu);
    total += s->bytes;
  }
  return total;
}

uint64_t TileCache::entries() const {
  uint64_t total = 0;
  for (const auto& s : shards_) {
    std::lock_guard lock(s->mu);
    total += s->map.size();
  }
  return total;
}

std::string TileCache::prometheus_text() const {
  return "# HELP cfdtiles_cache_bytes Bytes held by the tile cache (with bookkeeping).\n"
         "# TYPE cfdtiles_cache_bytes gauge\ncfdtiles_cache_bytes " +
         std::to_string(bytes()) +
         "\n# HELP cfdtiles_cache_budget_bytes Byte budget of the tile cache.\n"
         "# TYPE cfdtiles_cache_budget_bytes gauge\ncfdtiles_cache_budget_bytes " +
         std::to_string(budget_) +
         "\n# HELP cfdtiles_cache_entries Tiles held by the tile cache.\n"
         "# TYPE cfdtiles_cache_entries gauge\ncfdtiles_cache_entries " +
         std::to_string(entries()) + "\n";
}

}  // namespace cfdtiles::server
