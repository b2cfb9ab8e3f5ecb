#include "cfdtiles/build/tile_encoder.hpp"

#include <stdexcept>
#include <string>

namespace cfdtiles::build {

EncodedRegion encode_region(int64_t region, const RegionGrid& grid, const RegionPyramid& pyr, const ValueLayout& layout,
                            const NeighbourParts& nb, const TileSettings& settings) {
  const auto nq = layout.components.size();
  const int max_lod = static_cast<int>(pyr.levels.size()) - 1;
  EncodedRegion out;
  out.entry.id = region;
  out.entry.index = grid.index(region);
  out.entry.bounds = grid.region_box(region);
  out.entry.cells = pyr.cells;
  out.entry.tiles.resize(nq + 1);
  std::vector<float> values;
  std::vector<uint8_t> flags;
  auto key = [&](size_t q, int lod) {
    return TileKey{settings.time, static_cast<uint32_t>(region), static_cast<uint16_t>(q), static_cast<uint8_t>(lod)};
  };
  for (size_t q = 0; q < nq; ++q) {
    RegionTiles& rt = out.entry.tiles[q];
    for (int lod = 0; lod <= max_lod; ++lod) {
      const LodLevel& lv = pyr.levels[static_cast<size_t>(lod)];
      assemble_values(pyr, layout, nb, lod, q, settings.halo, values);
      EncodedTile tile;
      try {
        tile = encode_tile(values, settings.encoding, settings.shuffle, settings.zstd_level);
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error("cannot encode quantity " + settings.names.at(q) + " of region " +
                                 std::to_string(region) + " at LoD " + std::to_string(lod) + " as " +
                                 std::string(encoding_name(settings.encoding)) + ": " + e.what());
      }
      rt.bytes.push_back(tile.bytes.size());
      rt.min.push_back(lv.min[q]);
      rt.max.push_back(lv.max[q]);
      out.stored_bytes += tile.bytes.size();
      out.tiles.push_back(StoredTile{key(q, lod), settings.encoding, std::move(tile)});
    }
  }
  RegionTiles& ft = out.entry.tiles[nq];
  for (int lod = 0; lod <= max_lod; ++lod) {
    assemble_flags(pyr, layout, nb, lod, settings.halo, flags);
    EncodedTile tile = encode_bytes(flags, false, settings.zstd_level);
    ft.bytes.push_back(tile.bytes.size());
    ft.inferred.push_back(pyr.levels[static_cast<size_t>(lod)].inferred);
    out.stored_bytes += tile.bytes.size();
    out.tiles.push_back(StoredTile{key(nq, lod), Encoding::u8, std::move(tile)});
  }
  return out;
}

}  // namespace cfdtiles::build
