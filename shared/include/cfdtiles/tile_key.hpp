#pragma once
// A tile is keyed by (time, region, quantity, lod); see docs/dataset-format.md.
#include <compare>
#include <cstdint>
#include <functional>

namespace cfdtiles {

struct TileKey {
  uint32_t time = 0;      // index into manifest "times"
  uint32_t region = 0;    // region id
  uint16_t quantity = 0;  // index into manifest "quantities"
  uint8_t lod = 0;
  auto operator<=>(const TileKey&) const = default;  // sort order of tiles.idx
};

struct TileKeyHash {
  size_t operator()(const TileKey& k) const noexcept {
    uint64_t v = (uint64_t{k.time} << 40) ^ (uint64_t{k.region} << 16) ^ (uint64_t{k.quantity} << 8) ^ k.lod;
    return std::hash<uint64_t>{}(v * 0x9E3779B97F4A7C15ull);
  }
};

}  // namespace cfdtiles
