#include "cfdtiles/isosurface/tile_store.hpp"

#include <cmath>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/hash.hpp"
#include "cfdtiles/tile_decode.hpp"

namespace cfdtiles::iso {

TileStore::TileStore(const Manifest& m, const PackReader& pack, int quantity, int lod, uint32_t time)
    : m_(m),
      pack_(pack),
      quantity_(quantity),
      components_(m.quantities[static_cast<size_t>(quantity)].components),
      lod_(lod),
      time_(time) {}

bool TileStore::want(int64_t region) {
  if (!m_.region(region)) return false;
  slots_.try_emplace(region, nullptr);
  return true;
}

std::vector<int64_t> TileStore::unfilled() const {
  std::vector<int64_t> out;
  for (const auto& [region, values] : slots_)
    if (!values) out.push_back(region);
  return out;
}

bool TileStore::fill(int64_t region, std::string& error) {
  auto slot = slots_.find(region);
  const std::string what = "tile " + std::to_string(region) + "/" +
                           m_.quantities[static_cast<size_t>(quantity_)].name + "/" + std::to_string(lod_) +
                           " of time " + m_.times[time_];
  const IndexEntry* e = pack_.find(TileKey{time_, static_cast<uint32_t>(region), static_cast<uint16_t>(quantity_),
                                           static_cast<uint8_t>(lod_)});
  if (slot == slots_.end() || !e) {
    error = "tiles.idx: no " + what;
    return false;
  }
  std::vector<float> decoded;
  // Reads the frame (and a predicted tile's parents and flags), each checked against its hash.
  const DecodeResult decode = decode_values(pack_, m_, *e, decoded);
  const int64_t n = int64_t{1} << lod_, edge = tile_edge(lod_, m_.halo);
  const auto c = static_cast<size_t>(components_);
  if (!decode.ok()) {
    error = "tiles.pack: " + what + " does not decode (" + decode.check + ")";
    return false;
  }
  if (decoded.size() != static_cast<size_t>(edge * edge * edge) * c) {
    error = "tiles.pack: " + what + " does not decode to " + std::to_string(edge) + "^3 x " + std::to_string(c) +
            " values";
    return false;
  }
  auto own = std::make_unique<std::vector<float>>(static_cast<size_t>(n * n * n));
  const int64_t h = m_.halo;
  float* out = own->data();
  for (int64_t z = 0; z < n; ++z)
    for (int64_t y = 0; y < n; ++y) {
      const float* row = decoded.data() + static_cast<size_t>(((z + h) * edge + y + h) * edge + h) * c;
      if (c == 1) {
        std::copy(row, row + n, out);
      } else {
        // The magnitude in double, as the manifest's ranges are computed.
        for (int64_t x = 0; x < n; ++x) {
          const float* v = row + static_cast<size_t>(x) * c;
          out[x] = static_cast<float>(std::sqrt(static_cast<double>(v[0]) * v[0] + static_cast<double>(v[1]) * v[1] +
                                                static_cast<double>(v[2]) * v[2]));
        }
      }
      out += n;
    }
  slot->second = std::move(own);
  return true;
}

const float* TileStore::voxels(int64_t region) const {
  auto it = slots_.find(region);
  return it == slots_.end() || !it->second ? nullptr : it->second->data();
}

uint64_t TileStore::bytes() const {
  uint64_t b = 0;
  for (const auto& [region, values] : slots_)
    if (values) b += values->size() * sizeof(float);
  return b;
}

}  // namespace cfdtiles::iso
