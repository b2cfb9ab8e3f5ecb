#pragma once
// Decoding a tile of a pack, whatever its form: a plain frame, or a predicted one, whose
// parents (LoD d-1 .. 1 of the same time, region and quantity) and flags tiles are read from
// the same pack (tile_predict.hpp). Every frame read is checked against its entry's XXH64.
// Never throws on bad files: a DecodeResult names the check that failed.
#include <cstdint>
#include <span>
#include <vector>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/pack.hpp"

namespace cfdtiles {

// What a predicted tile's decoding needs besides its entry.
struct TileContext {
  uint16_t flags_quantity = 0;  // the `_flags` quantity's index (the last quantity)
  int halo = 0;
};
struct Manifest;
TileContext tile_context(const Manifest& m);
// A tile's values, decoded, with the components its manifest quantity has.
DecodeResult decode_values(const PackReader& pack, const Manifest& m, const IndexEntry& e, std::vector<float>& out);

// The tile's dense stored elements (unshuffled, little-endian), N^3 * components of them.
DecodeResult decode_elements(const PackReader& pack, const TileContext& ctx, const IndexEntry& e, int components,
                             std::vector<uint8_t>& out);
// The same from the entry's frame, already read and checked (the server has it in its cache).
DecodeResult decode_frame_elements(const PackReader& pack, const TileContext& ctx, const IndexEntry& e, int components,
                                   std::span<const uint8_t> frame, std::vector<uint8_t>& out);
// The tile's values (dequantised; a `_flags` tile's bytes as floats).
DecodeResult decode_values(const PackReader& pack, const TileContext& ctx, const IndexEntry& e, int components,
                           std::vector<float>& out);
// A stored frame, read and checked against the entry's hash.
DecodeResult read_frame(const PackReader& pack, const IndexEntry& e, std::vector<uint8_t>& frame);

}  // namespace cfdtiles
