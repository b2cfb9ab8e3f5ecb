#pragma once
// The decoded tiles an extraction holds: one quantity at one LoD and time, each region's own
// voxels only (2^lod per axis, x fastest; the halo is dropped: samples come from the region
// that owns them, see sample_block.hpp), vectors as their magnitude. Slots are added on the
// calling thread, then filled from any thread (each slot by one), then read or dropped.
#include <cstdint>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"

namespace cfdtiles::iso {

class TileStore {
 public:
  TileStore(const Manifest& m, const PackReader& pack, int quantity, int lod, uint32_t time);
  // Adds an empty slot for a non-empty region (no-op when it has one); false for a region
  // without tiles.
  bool want(int64_t region);
  // Regions that have a slot but no values yet.
  std::vector<int64_t> unfilled() const;
  // Decodes the region's tile into its slot; false + error naming the tile when it is
  // missing from the index, fails its index hash or does not decode.
  bool fill(int64_t region, std::string& error);
  // The region's voxels (n^3 floats), nullptr when it has no slot or no values.
  const float* voxels(int64_t region) const;
  template <class Pred>
  void drop_if(Pred pred) {
    for (auto it = slots_.begin(); it != slots_.end();) it = pred(it->first) ? slots_.erase(it) : std::next(it);
  }
  uint64_t bytes() const;  // held by the filled slots

 private:
  const Manifest& m_;
  const PackReader& pack_;
  int quantity_, components_, lod_;
  uint32_t time_;
  std::unordered_map<int64_t, std::unique_ptr<std::vector<float>>> slots_;
};

}  // namespace cfdtiles::iso
