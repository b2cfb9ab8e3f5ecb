#pragma once
// Internals shared by the handler's translation units.
#include <string>
#include <string_view>
#include <vector>

#include "cfdtiles/server/handler.hpp"

namespace cfdtiles::server::detail {

namespace http = boost::beast::http;

inline constexpr std::string_view kImmutable = "public, max-age=31536000, immutable";
inline constexpr std::string_view kRevalidate = "no-cache";

// Sends `body` as a cacheable entity: answers If-None-Match with 304 and, when `rangeable`,
// a single Range with 206 or 416 (If-Range respected). `res` carries the other headers.
void finish_entity(const Request& req, Response& res, ServeBody::value_type body, const std::string& etag,
                   bool rangeable);

// A 200 reply of `body` with its type and caching, through finish_entity.
Reply entity(const Request& req, Route route, std::string_view type, std::string_view cache_control,
             ServeBody::value_type body, const std::string& etag, bool rangeable);

// True (and `res` set to 304) when If-None-Match matches `etag`: lets callers skip reading.
bool not_modified(const Request& req, Response& res, const std::string& etag);

// GET /api/datasets/{ds}/isosurface?quantity=&value=&lod=[&time=][&bounds=][&colorBy=]
// (handler_iso.cpp).
Reply handle_isosurface(const Request& req, std::string_view query, const Context& ctx, const Dataset& d);

// GET /api/datasets[/...]: segments after "api".
Reply handle_api(const Request& req, const std::vector<std::string>& seg, std::string_view query, const Context& ctx);

}  // namespace cfdtiles::server::detail
