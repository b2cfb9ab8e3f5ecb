#include "cfdtiles/tile_decode.hpp"

#include "cfdtiles/hash.hpp"
#include "cfdtiles/manifest.hpp"
#include "cfdtiles/tile_predict.hpp"

namespace cfdtiles {

DecodeResult read_frame(const PackReader& pack, const IndexEntry& e, std::vector<uint8_t>& frame) {
  if (pack.read(e, frame) != std::errc{}) return {std::errc::io_error, "short read of the tile's frame"};
  if (xxh64(frame) != e.hash) return {std::errc::invalid_argument, "frame's XXH64 differs from the index's"};
  return {};
}

DecodeResult decode_elements(const PackReader& pack, const TileContext& ctx, const IndexEntry& e, int components,
                             std::vector<uint8_t>& out) {
  std::vector<uint8_t> frame;
  if (DecodeResult r = read_frame(pack, e, frame); !r.ok()) return r;
  return decode_frame_elements(pack, ctx, e, components, frame, out);
}

DecodeResult decode_frame_elements(const PackReader& pack, const TileContext& ctx, const IndexEntry& e, int components,
                                   std::span<const uint8_t> frame, std::vector<uint8_t>& out) {
  const auto enc = static_cast<Encoding>(e.encoding);
  const size_t elem = element_size(enc);
  const bool shuffled = (e.flags & kEntryShuffled) != 0;
  if (!(e.flags & kEntryPredicted)) return decompress_elements(frame, e.raw_size, elem, shuffled, out);

  if (e.lod == 0 || components < 1) return {std::errc::invalid_argument, "predicted tile at LoD 0"};
  const IndexEntry* parent = pack.find(TileKey{e.time, e.region, e.quantity, static_cast<uint8_t>(e.lod - 1)});
  const IndexEntry* flags = pack.find(TileKey{e.time, e.region, ctx.flags_quantity, e.lod});
  if (!parent) return {std::errc::invalid_argument, "predicted tile without its parent tile"};
  if (!flags || flags->encoding != static_cast<uint8_t>(Encoding::u8))
    return {std::errc::invalid_argument, "predicted tile without its flags tile"};
  if (parent->encoding != e.encoding) return {std::errc::invalid_argument, "parent tile has another encoding"};
  std::vector<uint8_t> parent_elements, flag_bytes, stream;
  if (DecodeResult r = decode_elements(pack, ctx, *parent, components, parent_elements); !r.ok()) return r;
  if (DecodeResult r = decode_elements(pack, ctx, *flags, 1, flag_bytes); !r.ok()) return r;
  if (DecodeResult r = decompress_elements(frame, e.raw_size, elem, shuffled, stream); !r.ok()) return r;
  PredictLayout t;
  t.n = int64_t{1} << e.lod;
  t.halo = ctx.halo;
  t.components = components;
  t.elem = elem;
  t.skip_inferred = skips_inferred(enc);
  return unpredict_elements(stream, flag_bytes, parent_elements, t, out);
}

DecodeResult decode_values(const PackReader& pack, const TileContext& ctx, const IndexEntry& e, int components,
                           std::vector<float>& out) {
  std::vector<uint8_t> elements;
  if (DecodeResult r = decode_elements(pack, ctx, e, components, elements); !r.ok()) return r;
  return dequantise(elements, static_cast<Encoding>(e.encoding), e.min, e.max, out);
}

TileContext tile_context(const Manifest& m) {
  return TileContext{static_cast<uint16_t>(m.quantities.empty() ? 0 : m.quantities.size() - 1), m.halo};
}

DecodeResult decode_values(const PackReader& pack, const Manifest& m, const IndexEntry& e, std::vector<float>& out) {
  if (e.quantity >= m.quantities.size()) return {std::errc::invalid_argument, "quantity index past the manifest's"};
  return decode_values(pack, tile_context(m), e, m.quantities[e.quantity].components, out);
}

}  // namespace cfdtiles
