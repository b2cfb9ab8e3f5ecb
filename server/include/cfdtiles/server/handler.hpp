#pragma once
// The request handler: a pure function from a parsed request header to a complete response,
// given one immutable catalog snapshot and the (thread-safe) cache and metrics. No sockets, no
// timers: the session code only moves bytes, so everything a client can influence is
// testable and fuzzable here.
#include <boost/beast/http/fields.hpp>
#include <boost/beast/http/message.hpp>
#include <boost/beast/http/status.hpp>
#include <functional>
#include <nlohmann/json.hpp>
#include <string_view>

#include "cfdtiles/server/body.hpp"
#include "cfdtiles/server/catalog.hpp"
#include "cfdtiles/server/iso_service.hpp"
#include "cfdtiles/server/metrics.hpp"
#include "cfdtiles/server/static_files.hpp"
#include "cfdtiles/server/tile_cache.hpp"

namespace cfdtiles::server {

// Only the header is ever read: requests with a body are refused before it is read.
using Request = boost::beast::http::request_header<>;
using Response = boost::beast::http::response<ServeBody>;

inline constexpr size_t kMaxTarget = 4096;  // longer request targets get 414

struct Context {
  const Catalog& catalog;
  TileCache& cache;
  Metrics& metrics;
  const StaticFiles* web = nullptr;  // nullptr without --web
  IsoService* iso = nullptr;         // nullptr: iso-surfaces are not served
};

struct Reply {
  Response res;
  Route route = Route::error;
  // Close the connection after this response: the client asked to, or the request's
  // framing cannot be trusted (body, Transfer-Encoding, bad Content-Length).
  bool close = false;
  // The dataset the request was about (its counters for /metrics), or nullptr.
  std::shared_ptr<DatasetCounters> counters;
  // Set when the answer takes long to make (an iso-surface not in the cache): `res` is then
  // unused and the session runs `deferred` on ctx.iso's workers, off the I/O thread, and
  // sends what it returns (complete, as handle() would have returned it).
  std::function<Reply()> deferred;
};

Reply handle(const Request& req, const Context& ctx);

// A JSON error document {"error": <reason phrase>, "detail": ...} plus the members of `extra`
// (an object, or null for none); also used by the session for requests the parser refused
// (431, 414, 400) before there was a Request.
Reply error_reply(boost::beast::http::status status, std::string_view detail, unsigned version, bool close,
                  const nlohmann::ordered_json& extra = nullptr);

}  // namespace cfdtiles::server
