// GET /api/datasets/{ds}/isosurface: the same binary glTF as `cfdtiles-preprocess
// isosurface` for the same parameters (isosurface/). Checks, the estimate's 422, the ETag's
// 304 and cache hits are answered at once; an extraction is deferred to ctx.iso's workers.
#include <cmath>
#include <charconv>

#include "cfdtiles/hash.hpp"
#include "cfdtiles/isosurface/extract.hpp"
#include "cfdtiles/isosurface/iso_glb.hpp"
#include "cfdtiles/isosurface/request.hpp"
#include "cfdtiles/server/http_util.hpp"
#include "handler_detail.hpp"

namespace cfdtiles::server::detail {
namespace {

constexpr std::string_view kGltf = "model/gltf-binary";

const char* param_name(iso::IsoParam p) {
  switch (p) {
    case iso::IsoParam::quantity: return "quantity";
    case iso::IsoParam::value: return "value";
    case iso::IsoParam::lod: return "lod";
    case iso::IsoParam::time: return "time";
    case iso::IsoParam::bounds: return "bounds";
    case iso::IsoParam::color_by: return "colorBy";
  }
  return "?";
}

// 400 whose detail starts with the parameter's name, also given as "parameter".
Reply bad_param(const Request& req, std::string_view name, const std::string& why) {
  return error_reply(http::status::bad_request, std::string(name) + ": " + why, req.version(), false,
                     {{"parameter", std::string(name)}});
}

Reply too_many(const Request& req, uint64_t triangles, uint64_t limit, bool estimate) {
  const std::string what = estimate ? "an estimated " : "at least ";
  return error_reply(http::status::unprocessable_entity,
                     "the surface has " + what + std::to_string(triangles) + " triangles, over the server's limit of " +
                         std::to_string(limit) + "; ask for a coarser lod or smaller bounds",
                     req.version(), false, {{estimate ? "estimate" : "atLeast", triangles}, {"limit", limit}});
}

// A query value percent-decoded; nullopt when the escape is bad.
std::optional<std::string> decoded(std::string_view raw) { return decode_segment(raw); }

Reply glb_entity(const Request& req, IsoService::Bytes glb, const std::string& etag) {
  ServeBody::value_type body;
  body.data = reinterpret_cast<const uint8_t*>(glb->data());
  body.size = glb->size();
  body.owner = std::move(glb);
  return entity(req, Route::isosurface, kGltf, kImmutable, std::move(body), etag, true);
}

}  // namespace

Reply handle_isosurface(const Request& req, std::string_view query, const Context& ctx, const Dataset& d) {
  const Manifest& m = d.manifest;
  iso::IsoRequest ask;
  auto text = [&](std::string_view name, bool required, std::optional<std::string>& out) -> std::optional<Reply> {
    const auto raw = query_param(query, name);
    if (!raw) {
      if (required) return bad_param(req, name, "missing");
      return std::nullopt;
    }
    out = decoded(*raw);
    if (!out) return bad_param(req, name, "bad percent-escape");
    return std::nullopt;
  };
  std::optional<std::string> quantity, value, lod, bounds;
  for (auto [name, required, into] :
       {std::tuple{"quantity", true, &quantity}, std::tuple{"value", true, &value}, std::tuple{"lod", true, &lod},
        std::tuple{"time", false, &ask.time}, std::tuple{"bounds", false, &bounds},
        std::tuple{"colorBy", false, &ask.color_by}})
    if (auto refused = text(name, required, *into)) return std::move(*refused);
  ask.quantity = *quantity;
  {
    const char* b = value->data();
    const char* e = b + value->size();
    const auto [p, ec] = std::from_chars(b, e, ask.value);
    if (ec != std::errc() || p != e || b == e || !std::isfinite(ask.value))
      return bad_param(req, "value", "expected a finite number, got '" + *value + "'");
  }
  const auto l = parse_uint(*lod);
  if (!l || *l > 64) return bad_param(req, "lod", "expected an integer 0.." + std::to_string(m.max_lod) + ", got '" + *lod + "'");
  ask.lod = static_cast<int>(*l);
  if (bounds) {
    ask.bounds = iso::parse_bounds(*bounds);
    if (!ask.bounds)
      return bad_param(req, "bounds", "expected six finite numbers x0,y0,z0,x1,y1,z1 with x0<=x1, y0<=y1, z0<=z1");
  }
  iso::IsoError why;
  const auto resolved = iso::resolve(m, ask, why);
  if (!resolved) return bad_param(req, param_name(why.param), why.message);
  if (!ctx.iso)
    return error_reply(http::status::service_unavailable, "this server does not make iso-surfaces", req.version(), false);

  const uint64_t limit = ctx.iso->max_triangles();
  const uint64_t estimate = iso::estimate_triangles(m, *resolved);
  if (estimate > limit) return too_many(req, estimate, limit, true);

  // The bytes are a function of the dataset's manifest and tiles and of the canonical
  // request (which names the format version): so is the ETag.
  const std::string key = iso::canonical_text(*resolved) + "\n" + d.manifest_etag + "\n" + d.index_etag;
  const std::string etag = quoted_etag(xxh64(std::span(reinterpret_cast<const uint8_t*>(key.data()), key.size())), "-iso");
  Reply r;
  r.route = Route::isosurface;
  r.res.version(req.version());
  r.res.set(http::field::content_type, kGltf);
  r.res.set(http::field::cache_control, kImmutable);
  if (not_modified(req, r.res, etag)) return r;
  if (auto hit = ctx.iso->cached(etag)) return glb_entity(req, std::move(hit), etag);

  r.deferred = [req, &d, resolved = *resolved, etag, iso = ctx.iso, limit]() -> Reply {
    try {
      iso::ExtractOptions o;
      o.threads = 1;  // the service's workers are the parallelism
      o.max_triangles = limit;
      const iso::ExtractResult x = iso::extract(d.manifest, *d.pack, resolved, o);
      if (x.status == iso::ExtractStatus::too_many_triangles) return too_many(req, x.triangles_at_least, limit, false);
      if (x.status != iso::ExtractStatus::ok)
        return error_reply(http::status::internal_server_error, x.error, req.version(), false);
      auto glb = std::make_shared<const std::string>(iso::iso_glb(d.manifest, resolved, x));
      iso->cache(etag, glb);
      return glb_entity(req, std::move(glb), etag);
    } catch (const std::exception& e) {  // past 2^32 vertices or the 4 GiB GLB limit, or out of memory
      return error_reply(http::status::internal_server_error, std::string("iso-surface: ") + e.what(), req.version(),
                         false);
    }
  };
  return r;
}

}  // namespace cfdtiles::server::detail
