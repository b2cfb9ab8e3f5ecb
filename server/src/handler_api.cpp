// The dataset endpoints under /api/datasets (docs/design.md "Dataset and HTTP", docs/dataset-format.md "HTTP").
#include <bit>
#include <charconv>
#include <cstring>

#include "cfdtiles/grid.hpp"
#include "cfdtiles/hash.hpp"
#include "cfdtiles/tile_decode.hpp"
#include "cfdtiles/server/http_util.hpp"
#include "handler_detail.hpp"

namespace cfdtiles::server::detail {

static_assert(std::endian::native == std::endian::little, "raw tiles are sent as the host's float32");

namespace {

Reply not_found(const Request& req, std::string detail) {
  return error_reply(http::status::not_found, detail, req.version(), false);
}
Reply bad_request(const Request& req, std::string detail) {
  return error_reply(http::status::bad_request, detail, req.version(), false);
}

// 404 naming the dataset's times, in the detail and as a "times" array.
Reply time_not_found(const Request& req, const Dataset& d, const std::string& asked) {
  std::string list;
  for (const std::string& t : d.manifest.times) list += (list.empty() ? "" : " ") + t;
  return error_reply(http::status::not_found,
                     "dataset " + d.name + " has no time '" + asked + "'; times: " + list, req.version(), false,
                     {{"times", d.manifest.times}});
}

// Shortest text that reads back as exactly `v` (and much cheaper than printf's %.17g).
std::string number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

// Stored frame → what ?format=raw sends: float32 values, or the bytes themselves for u8. A
// predicted tile is decoded with its parents and flags tiles from the same pack.
DecodeResult decode_raw(const Dataset& d, const IndexEntry& e, const std::vector<uint8_t>& frame,
                        std::vector<uint8_t>& out) {
  const auto enc = static_cast<Encoding>(e.encoding);
  const Manifest& m = d.manifest;
  if (e.quantity >= m.quantities.size()) return {std::errc::invalid_argument, "quantity index past the manifest's"};
  std::vector<uint8_t> elements;
  if (DecodeResult r = decode_frame_elements(*d.pack, tile_context(m), e, m.quantities[e.quantity].components, frame,
                                             enc == Encoding::u8 ? out : elements);
      !r.ok())
    return r;
  if (enc == Encoding::u8) return {};
  std::vector<float> values;
  if (DecodeResult r = dequantise(elements, enc, e.min, e.max, values); !r.ok()) return r;
  out.resize(values.size() * sizeof(float));
  std::memcpy(out.data(), values.data(), out.size());
  return {};
}

// The tile's bytes (stored or decoded) from the cache, or read, verified and cached.
// nullptr + detail on damage.
SharedBytes tile_bytes(const Context& ctx, uint64_t ds, const Dataset& d, const IndexEntry& e, bool raw,
                       std::string& detail) {
  const CacheKey key{ds, e.key(), raw};
  if (SharedBytes hit = ctx.cache.get(key)) {
    ctx.metrics.cache_hit();
    return hit;
  }
  ctx.metrics.cache_miss();
  SharedBytes stored = raw ? ctx.cache.get(CacheKey{ds, e.key(), false}) : nullptr;
  if (!stored) {
    auto frame = std::make_shared<std::vector<uint8_t>>();
    if (d.pack->read(e, *frame) != std::errc{}) {
      detail = "tiles.pack: short read at offset " + std::to_string(e.offset) + " (file truncated?)";
      return nullptr;
    }
    if (xxh64(*frame) != e.hash) {
      detail = "tiles.pack: tile bytes at offset " + std::to_string(e.offset) + " do not match their index hash";
      return nullptr;
    }
    stored = std::move(frame);
    ctx.cache.put(CacheKey{ds, e.key(), false}, stored);
    if (!raw) return stored;
  }
  auto decoded = std::make_shared<std::vector<uint8_t>>();
  if (const DecodeResult r = decode_raw(d, e, *stored, *decoded); !r.ok()) {
    detail = "tiles.pack: tile at offset " + std::to_string(e.offset) + " does not decode: " + r.check;
    return nullptr;
  }
  SharedBytes out = std::move(decoded);
  ctx.cache.put(key, out);
  return out;
}

Reply tile(const Request& req, const std::vector<std::string>& seg, std::string_view query, const Context& ctx,
           const Dataset& d) {
  const uint64_t ds = d.uid;
  const Manifest& m = d.manifest;
  const auto region = parse_uint(seg[4]);
  if (!region || *region > UINT32_MAX) return bad_request(req, "region must be an integer id, got '" + seg[4] + "'");
  const int q = m.quantity_index(seg[5]);
  if (q < 0) return not_found(req, "dataset " + d.name + " has no quantity '" + seg[5] + "'");
  const auto lod = parse_uint(seg[6]);
  if (!lod) return bad_request(req, "lod must be an integer, got '" + seg[6] + "'");
  if (*lod > static_cast<uint64_t>(m.max_lod))
    return not_found(req, "lod " + seg[6] + " > max_lod " + std::to_string(m.max_lod));
  // ?time=NAME: a name of the manifest's "times", exactly as listed (percent-decoded);
  // without it the first time, so single-time URLs keep working.
  int64_t time = 0;
  if (auto t = query_param(query, "time")) {
    const auto name = decode_segment(*t);
    time = name ? m.time_index(*name) : -1;
    if (time < 0) return time_not_found(req, d, name ? *name : std::string(*t));
  }
  bool raw = false;
  if (auto f = query_param(query, "format")) {
    if (*f == "raw")
      raw = true;
    else if (*f != "stored" && *f != "zstd")
      return bad_request(req, "format must be raw, stored or zstd");
  }
  if (!m.region(static_cast<int64_t>(*region)))
    return not_found(req, "region " + seg[4] + " has no tiles (empty or outside the grid)");
  const IndexEntry* e = d.pack->find(TileKey{static_cast<uint32_t>(time), static_cast<uint32_t>(*region),
                                             static_cast<uint16_t>(q), static_cast<uint8_t>(*lod)});
  if (!e) return not_found(req, "no tile " + seg[4] + "/" + seg[5] + "/" + seg[6] + " in tiles.idx");

  Reply r;
  r.route = Route::tile;
  r.res.version(req.version());
  r.res.result(http::status::ok);
  const auto enc = static_cast<Encoding>(e->encoding);
  const int64_t n = tile_edge(static_cast<int>(e->lod), m.halo);
  const std::string shape = std::to_string(n) + "," + std::to_string(n) + "," + std::to_string(n) + "," +
                            std::to_string(m.quantities[static_cast<size_t>(q)].components);
  r.res.set(http::field::content_type, "application/octet-stream");
  r.res.set(http::field::cache_control, kImmutable);
  r.res.set("X-Tile-Shape", shape);
  r.res.set("X-Tile-Dtype", raw ? (enc == Encoding::u8 ? "uint8" : "float32") : dtype_name(enc));
  r.res.set("X-Tile-Encoding", encoding_name(enc));
  r.res.set("X-Tile-Shuffle", raw || !(e->flags & kEntryShuffled) ? "0" : "1");
  r.res.set("X-Tile-Predicted", raw || !(e->flags & kEntryPredicted) ? "0" : "1");
  r.res.set("X-Tile-Min", number(e->min));
  r.res.set("X-Tile-Max", number(e->max));
  r.res.set("X-Tile-Format", raw ? "raw" : "stored");
  r.res.set("X-Tile-Time", m.times[static_cast<size_t>(time)]);
  const std::string etag = quoted_etag(e->hash, raw ? "-raw" : "");
  if (not_modified(req, r.res, etag)) return r;  // no read needed
  std::string detail;
  SharedBytes bytes = tile_bytes(ctx, ds, d, *e, raw, detail);
  if (!bytes) return error_reply(http::status::internal_server_error, detail, req.version(), false);
  finish_entity(req, r.res, ServeBody::value_type::bytes(std::move(bytes)), etag, true);
  return r;
}


Reply dataset_reply(const Request& req, const std::vector<std::string>& seg, std::string_view query,
                    const Context& ctx, const Dataset& d);

// 503 for every URL of a dataset that is configured but cannot be served.
Reply unavailable_reply(const Request& req, const UnavailableDataset& u) {
  Reply r = error_reply(http::status::service_unavailable, "dataset " + u.name + " is unavailable: " + u.error,
                        req.version(), false);
  r.res.set(http::field::retry_after, "5");
  r.counters = u.counters;
  return r;
}

}  // namespace

Reply handle_api(const Request& req, const std::vector<std::string>& seg, std::string_view query, const Context& ctx) {
  // seg[0] == "api"
  if (seg.size() < 2 || seg[1] != "datasets") return not_found(req, "no such API path; try /api/datasets");
  if (seg.size() == 2)
    return entity(req, Route::datasets, "application/json", kRevalidate,
                  ServeBody::value_type::bytes(ctx.catalog.list_json()), ctx.catalog.list_etag(), false);
  const int ds = ctx.catalog.find(seg[2]);
  if (ds < 0) {
    if (const UnavailableDataset* u = ctx.catalog.find_unavailable(seg[2])) return unavailable_reply(req, *u);
    return not_found(req, "no dataset '" + seg[2] + "'");
  }
  const Dataset& d = *ctx.catalog.datasets()[static_cast<size_t>(ds)];
  Reply r = dataset_reply(req, seg, query, ctx, d);
  r.counters = d.counters;
  return r;
}

namespace {

Reply dataset_reply(const Request& req, const std::vector<std::string>& seg, std::string_view query,
                    const Context& ctx, const Dataset& d) {
  if (seg.size() == 3)
    return entity(req, Route::manifest, "application/json", kRevalidate, ServeBody::value_type::bytes(d.manifest_bytes),
                  d.manifest_etag, false);
  const std::string& what = seg[3];
  if (what == "tiles" && seg.size() == 7) return tile(req, seg, query, ctx, d);
  if (seg.size() == 4) {
    if (what == "geometry") {
      if (!d.geometry) return not_found(req, "dataset " + d.name + " has no geometry");
      return entity(req, Route::geometry, "model/gltf-binary", kRevalidate,
                    ServeBody::value_type::file_slice(d.geometry->file, 0, d.geometry->size), d.geometry->etag, true);
    }
    if (what == "isosurface") return handle_isosurface(req, query, ctx, d);
    if (what == "index")
      return entity(req, Route::index, "application/octet-stream", kRevalidate,
                    ServeBody::value_type::bytes(d.index_bytes), d.index_etag, true);
    if (what == "pack")
      return entity(req, Route::pack, "application/octet-stream", kRevalidate,
                    ServeBody::value_type::file_slice(d.pack_file.file, 0, d.pack_file.size), d.pack_file.etag, true);
  }
  if (what == "tiles") return not_found(req, "tile URLs are /api/datasets/{ds}/tiles/{region}/{quantity}/{lod}");
  return not_found(req, "no such dataset resource '" + what + "'");
}

}  // namespace
}  // namespace cfdtiles::server::detail
