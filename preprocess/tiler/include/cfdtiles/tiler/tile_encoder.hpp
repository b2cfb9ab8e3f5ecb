#pragma once
// Turns one region's pyramid (plus its neighbours' parts) into stored tiles: halo
// assembled, values encoded (f32/f16/q16/q8), optionally byte-shuffled, one zstd frame per
// tile (LoD >= 1, where that pays, predicted from the parent tile and the flags); `_flags` last as u8. Also fills the region's manifest entry (per-LoD bytes,
// min/max over the region's own voxels, inferred counts).
#include <cstdint>
#include <vector>

#include "cfdtiles/tiler/halo.hpp"
#include "cfdtiles/codec.hpp"
#include "cfdtiles/grid.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/tile_key.hpp"

namespace cfdtiles::build {

struct TileSettings {
  std::vector<std::string> names;  // per value quantity (for error messages)
  Encoding encoding = Encoding::f32;
  bool shuffle = false;  // measured: shuffled real tiles compress worse
  int zstd_level = 3;
  int halo = 1;
  bool predict = true;         // value tiles of LoD >= 1 predicted where that pays (tile_predict.hpp)
  bool predict_every = false;  // every value tile of LoD >= 1 predicted (tests of the decoders)
  uint32_t time = 0;  // the tiles' time index (position in the dataset's times)
};

struct StoredTile {
  TileKey key;
  Encoding encoding;
  EncodedTile tile;
};

struct EncodedRegion {
  std::vector<StoredTile> tiles;  // sorted by key: quantity, then lod
  Region entry;                   // manifest entry; tiles[q] parallel to quantities, `_flags` last
  uint64_t stored_bytes = 0;
};

EncodedRegion encode_region(int64_t region, const RegionGrid& grid, const RegionPyramid& pyr, const ValueLayout& layout,
                            const NeighbourParts& nb, const TileSettings& settings);

}  // namespace cfdtiles::build
