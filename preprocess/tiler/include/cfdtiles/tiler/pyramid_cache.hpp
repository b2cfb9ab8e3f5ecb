#pragma once
// Pyramids built by the halo pass, kept for the tile pass while they fit a byte cap, so that
// the tile pass neither reads a partition's bucket again nor rebuilds its pyramids (on a
// 1 M-cell case that was about a third of the tile pass). A partition is kept whole or not at
// all: its bucket is read whole either way. The pyramids are the ones the tile pass would
// build (the same records in the same order), so the output does not depend on the cap.
#include <cstdint>
#include <map>
#include <mutex>
#include <optional>
#include <utility>
#include <vector>

#include "cfdtiles/tiler/lod_builder.hpp"

namespace cfdtiles::build {

class PyramidCache {
 public:
  using Entry = std::pair<int64_t, RegionPyramid>;  // region id, its pyramid

  explicit PyramidCache(uint64_t cap_bytes) : cap_(cap_bytes) {}

  // Claims `bytes` of the cap for one partition; false (nothing claimed) when they do not fit.
  bool reserve(uint64_t bytes) {
    std::lock_guard lock(mu_);
    if (used_ + bytes > cap_) return false;
    used_ += bytes;
    return true;
  }
  // Stores the pyramids of a partition whose bytes were reserved.
  void put(int64_t partition, uint64_t bytes, std::vector<Entry> pyramids) {
    std::lock_guard lock(mu_);
    partitions_[partition] = Held{bytes, std::move(pyramids)};
  }
  // The stored pyramids of a partition (removed, their bytes released); nullopt if not kept.
  std::optional<std::vector<Entry>> take(int64_t partition) {
    std::lock_guard lock(mu_);
    auto it = partitions_.find(partition);
    if (it == partitions_.end()) return std::nullopt;
    std::vector<Entry> out = std::move(it->second.pyramids);
    used_ -= it->second.bytes;
    partitions_.erase(it);
    return out;
  }

 private:
  struct Held {
    uint64_t bytes = 0;
    std::vector<Entry> pyramids;
  };
  std::mutex mu_;
  uint64_t cap_;
  uint64_t used_ = 0;
  std::map<int64_t, Held> partitions_;
};

}  // namespace cfdtiles::build
