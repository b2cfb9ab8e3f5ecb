// Routing, request framing checks, conditional/range logic and the non-dataset endpoints.
#include "cfdtiles/server/handler.hpp"

#include <boost/beast/core/string.hpp>
#include <boost/beast/http/rfc7230.hpp>
#include <ctime>

#include "cfdtiles/server/http_util.hpp"
#include "handler_detail.hpp"

namespace cfdtiles::server {

namespace http = boost::beast::http;

namespace {

constexpr std::string_view kAllow = "GET, HEAD, OPTIONS";
constexpr std::string_view kExpose =
    "ETag, Content-Range, Content-Length, Accept-Ranges, X-Tile-Shape, X-Tile-Dtype, X-Tile-Encoding, "
    "X-Tile-Shuffle, X-Tile-Predicted, X-Tile-Min, X-Tile-Max, X-Tile-Format, X-Tile-Time";

// The Date header, rebuilt at most once a second per thread.
const std::string& date_now() {
  thread_local std::time_t last = 0;
  thread_local std::string text;
  const std::time_t now = std::time(nullptr);
  if (now != last) {
    last = now;
    text = http_date(now);
  }
  return text;
}

// RFC 9112 9.3: HTTP/1.1 persists unless "Connection: close"; HTTP/1.0 only with "keep-alive".
bool wants_keep_alive(const Request& req) {
  bool keep = req.version() >= 11;
  for (auto it = req.find(http::field::connection); it != req.end() && it->name() == http::field::connection; ++it) {
    for (const auto& token : http::token_list{it->value()}) {
      if (boost::beast::iequals(token, "close")) return false;
      if (boost::beast::iequals(token, "keep-alive")) keep = true;
    }
  }
  return keep;
}

// Headers every response carries.
void decorate(Response& res, bool close) {
  res.set(http::field::server, "cfdtiles-serve");
  res.set(http::field::date, date_now());
  res.set(http::field::access_control_allow_origin, "*");
  res.set(http::field::access_control_expose_headers, kExpose);
  res.set("X-Content-Type-Options", "nosniff");
  res.keep_alive(!close);
}

Reply text_reply(const Request& req, Route route, std::string body, std::string_view type) {
  Reply r;
  r.route = route;
  r.res.version(req.version());
  r.res.result(http::status::ok);
  r.res.set(http::field::content_type, type);
  r.res.set(http::field::cache_control, "no-store");
  r.res.body() = ServeBody::value_type::text(std::move(body));
  r.res.content_length(r.res.body().size);
  return r;
}

Reply options_reply(const Request& req) {
  Reply r;
  r.route = Route::options;
  r.res.version(req.version());
  r.res.result(http::status::no_content);
  r.res.set(http::field::allow, kAllow);
  r.res.set(http::field::access_control_allow_methods, kAllow);
  r.res.set(http::field::access_control_allow_headers, "Range, If-None-Match, If-Range, Cache-Control");
  r.res.set(http::field::access_control_max_age, "86400");
  return r;
}

Reply static_reply(const Request& req, std::string_view path, const std::vector<std::string>& seg, const Context& ctx) {
  if (!ctx.web)
    return error_reply(http::status::not_found, "no such API path (and no --web directory)", req.version(), false);
  const StaticLookup found = ctx.web->find(seg);
  if (found.kind == StaticLookup::missing)
    return error_reply(http::status::not_found, "no such file", req.version(), false);
  if (found.kind == StaticLookup::redirect) {
    Reply r;
    r.route = Route::static_file;
    r.res.version(req.version());
    r.res.result(http::status::moved_permanently);
    r.res.set(http::field::location, std::string(path) + "/");
    r.res.content_length(0);
    return r;
  }
  Reply r =
      detail::entity(req, Route::static_file, found.file.mime, detail::kRevalidate,
                     ServeBody::value_type::file_slice(found.file.file, 0, found.file.size), found.file.etag, true);
  r.res.set(http::field::last_modified, http_date(found.file.mtime));
  return r;
}

// Framing checks on the raw header fields, before anything else: a request whose length
// cannot be trusted is refused and its connection closed, so no byte of it can be read as
// the start of another request (request smuggling).
std::optional<Reply> check_framing(const Request& req) {
  const unsigned v = req.version();
  if (req.count(http::field::transfer_encoding) > 0)
    return error_reply(http::status::bad_request, "Transfer-Encoding is not accepted (no request bodies)", v, true);
  const size_t lengths = req.count(http::field::content_length);
  if (lengths > 1) return error_reply(http::status::bad_request, "more than one Content-Length", v, true);
  if (lengths == 1) {
    const auto n = parse_uint(req[http::field::content_length]);
    if (!n) return error_reply(http::status::bad_request, "Content-Length is not a number", v, true);
    if (*n > 0) return error_reply(http::status::bad_request, "request bodies are not accepted", v, true);
  }
  if (v != 10 && v != 11)
    return error_reply(http::status::http_version_not_supported, "HTTP/1.0 and HTTP/1.1 only", 11, true);
  if (v == 11 && req.count(http::field::host) != 1)
    return error_reply(http::status::bad_request, "HTTP/1.1 needs exactly one Host header", v, true);
  return std::nullopt;
}

Reply route(const Request& req, const Context& ctx) {
  const unsigned v = req.version();
  const std::string_view target = req.target();
  if (target.size() > kMaxTarget)
    return error_reply(http::status::uri_too_long,
                       "request target longer than " + std::to_string(kMaxTarget) + " bytes", v, false);
  const http::verb method = req.method();
  if (method != http::verb::get && method != http::verb::head && method != http::verb::options) {
    Reply r = error_reply(http::status::method_not_allowed, "only GET, HEAD and OPTIONS", v, false);
    r.res.set(http::field::allow, kAllow);
    return r;
  }
  if (method == http::verb::options && target == "*") return options_reply(req);
  if (target.empty() || target.front() != '/')
    return error_reply(http::status::bad_request, "request target must be an absolute path", v, false);
  const Target t = split_target(target);
  auto seg = split_path(t.path);
  if (!seg)
    return error_reply(http::status::bad_request,
                       "bad path: empty, '.' or '..' segment, bad %-escape, or encoded '/', '\\\\' or control byte", v,
                       false);
  if (method == http::verb::options) return options_reply(req);
  if (seg->size() >= 1 && (*seg)[0] == "api") return detail::handle_api(req, *seg, t.query, ctx);
  if (seg->size() == 1 && (*seg)[0] == "healthz") {
    // The server is healthy while it serves: unavailable datasets are named, the status stays 200
    // so that one bad dataset does not take the healthy ones out of a load balancer.
    std::string text = "ok\n";
    for (const auto& u : ctx.catalog.unavailable()) text += "unavailable: " + u.name + ": " + u.error + "\n";
    return text_reply(req, Route::healthz, std::move(text), "text/plain; charset=utf-8");
  }
  if (seg->size() == 1 && (*seg)[0] == "metrics")
    return text_reply(req, Route::metrics,
                      ctx.metrics.prometheus_text(ctx.cache.prometheus_text() + ctx.catalog.prometheus_text()),
                      "text/plain; version=0.0.4; charset=utf-8");
  return static_reply(req, t.path, *seg, ctx);
}

}  // namespace

Reply error_reply(http::status status, std::string_view detail, unsigned version, bool close,
                  const nlohmann::ordered_json& extra) {
  Reply r;
  r.route = Route::error;
  r.close = close;
  r.res.version(version == 10 ? 10 : 11);
  r.res.result(status);
  r.res.set(http::field::content_type, "application/json");
  r.res.set(http::field::cache_control, "no-store");
  nlohmann::ordered_json doc = {{"error", std::string(http::obsolete_reason(status))},
                                {"detail", std::string(detail)}};
  if (extra.is_object()) doc.update(extra);
  // Bytes that are not UTF-8 (a request path, a file name) are replaced, never an exception.
  std::string body = doc.dump(-1, ' ', false, nlohmann::ordered_json::error_handler_t::replace) + "\n";
  r.res.body() = ServeBody::value_type::text(std::move(body));
  r.res.content_length(r.res.body().size);
  decorate(r.res, close);
  return r;
}

Reply handle(const Request& req, const Context& ctx) {
  if (auto refused = check_framing(req)) return std::move(*refused);
  Reply r = route(req, ctx);
  r.close = r.close || !wants_keep_alive(req);
  if (r.deferred) {
    r.deferred = [job = std::move(r.deferred), close = r.close, head = req.method() == http::verb::head] {
      Reply d = job();
      d.close = d.close || close;
      decorate(d.res, d.close);
      if (head) d.res.body().clear();
      return d;
    };
    return r;
  }
  decorate(r.res, r.close);
  if (req.method() == http::verb::head) r.res.body().clear();  // Content-Length stays
  return r;
}

namespace detail {

bool not_modified(const Request& req, Response& res, const std::string& etag) {
  const auto inm = req.find(http::field::if_none_match);
  if (inm == req.end() || !etag_matches_any(inm->value(), etag)) return false;
  res.result(http::status::not_modified);
  res.set(http::field::etag, etag);
  res.body().clear();
  return true;
}

Reply entity(const Request& req, Route route, std::string_view type, std::string_view cache_control,
             ServeBody::value_type body, const std::string& etag, bool rangeable) {
  Reply r;
  r.route = route;
  r.res.version(req.version());
  r.res.result(http::status::ok);
  r.res.set(http::field::content_type, type);
  r.res.set(http::field::cache_control, cache_control);
  finish_entity(req, r.res, std::move(body), etag, rangeable);
  return r;
}

void finish_entity(const Request& req, Response& res, ServeBody::value_type body, const std::string& etag,
                   bool rangeable) {
  if (not_modified(req, res, etag)) return;  // If-None-Match wins over Range (RFC 9110 13.2.2)
  res.set(http::field::etag, etag);
  const uint64_t size = body.size;
  if (rangeable) {
    res.set(http::field::accept_ranges, "bytes");
    const auto range = req.find(http::field::range);
    const auto if_range = req.find(http::field::if_range);
    // If-Range: the range applies only to the representation the client already has
    // (strong comparison, so a weak or stale validator gets the whole entity).
    const bool range_applies = range != req.end() && (if_range == req.end() || if_range->value() == etag);
    ByteRange br;
    const RangeKind kind = range_applies ? parse_range(range->value(), size, br) : RangeKind::none;
    if (kind == RangeKind::unsatisfiable) {
      Reply e = error_reply(http::status::range_not_satisfiable,
                            "range outside 0-" + std::to_string(size ? size - 1 : 0), req.version(), false);
      res.result(http::status::range_not_satisfiable);
      res.set(http::field::content_range, "bytes */" + std::to_string(size));
      res.set(http::field::content_type, "application/json");
      res.set(http::field::cache_control, "no-store");
      res.body() = std::move(e.res.body());
      res.content_length(res.body().size);
      return;
    }
    if (kind == RangeKind::satisfiable) {
      res.result(http::status::partial_content);
      res.set(http::field::content_range,
              "bytes " + std::to_string(br.first) + "-" + std::to_string(br.last) + "/" + std::to_string(size));
      body.slice(br.first, br.length());
    }
  }
  res.body() = std::move(body);
  res.content_length(res.body().size);
}

}  // namespace detail
}  // namespace cfdtiles::server
