#include "cfdtiles/tiler/tile_encoder.hpp"

#include <stdexcept>
#include <string>

#include "cfdtiles/tile_predict.hpp"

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
  auto key = [&](size_t q, int lod) {
    return TileKey{settings.time, static_cast<uint32_t>(region), static_cast<uint16_t>(q), static_cast<uint8_t>(lod)};
  };
  // Flags first: value tiles of LoD >= 1 may be predicted from them and from their parent, and
  // their frames' sizes enter that choice.
  std::vector<std::vector<uint8_t>> flags(static_cast<size_t>(max_lod) + 1);
  std::vector<EncodedTile> flag_tiles(static_cast<size_t>(max_lod) + 1);
  for (int lod = 0; lod <= max_lod; ++lod) {
    assemble_flags(pyr, layout, nb, lod, settings.halo, flags[static_cast<size_t>(lod)]);
    flag_tiles[static_cast<size_t>(lod)] = encode_bytes(flags[static_cast<size_t>(lod)], false, settings.zstd_level);
  }
  const size_t elem = element_size(settings.encoding);
  for (size_t q = 0; q < nq; ++q) {
    RegionTiles& rt = out.entry.tiles[q];
    std::vector<uint8_t> parent;  // the previous LoD's dense elements
    uint64_t chain = 0;           // the bytes of the previous LoD's frame and those it is decoded with
    for (int lod = 0; lod <= max_lod; ++lod) {
      const LodLevel& lv = pyr.levels[static_cast<size_t>(lod)];
      assemble_values(pyr, layout, nb, lod, q, settings.halo, values);
      EncodedTile tile;
      try {
        ElementTile el = encode_elements(values, settings.encoding);
        const auto dense = [&] {
          return compress_elements(el.bytes, elem, settings.shuffle, settings.zstd_level, el.min, el.max);
        };
        const uint64_t flag_bytes = flag_tiles[static_cast<size_t>(lod)].bytes.size();
        const bool measured = compare_frames(lod, lv.inferred) && !settings.predict_every;
        if (settings.predict && lod > 0 && (measured || settings.predict_every || enough_inferred(lod, lv.inferred))) {
          PredictLayout t;
          t.n = lv.n;
          t.halo = settings.halo;
          t.components = layout.components[q];
          t.elem = elem;
          t.skip_inferred = skips_inferred(settings.encoding);
          std::vector<uint8_t> stream = predict_elements(el.bytes, flags[static_cast<size_t>(lod)], parent, t);
          tile = compress_elements(std::move(stream), elem, settings.shuffle, settings.zstd_level, el.min, el.max);
          tile.predicted = true;
          if (measured) {
            EncodedTile d = dense();
            if (!prediction_pays(tile.bytes.size(), flag_bytes, chain, d.bytes.size())) tile = std::move(d);
          }
        } else {
          tile = dense();
        }
        chain = tile.bytes.size() + (tile.predicted ? flag_bytes + chain : 0);
        parent = std::move(el.bytes);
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
    EncodedTile tile = std::move(flag_tiles[static_cast<size_t>(lod)]);
    ft.bytes.push_back(tile.bytes.size());
    ft.inferred.push_back(pyr.levels[static_cast<size_t>(lod)].inferred);
    out.stored_bytes += tile.bytes.size();
    out.tiles.push_back(StoredTile{key(nq, lod), Encoding::u8, std::move(tile)});
  }
  return out;
}

}  // namespace cfdtiles::build
