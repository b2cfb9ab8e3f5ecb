#pragma once
// Small HTTP helpers without sockets: target splitting, percent-decoding, Range and
// If-None-Match evaluation, ETags, dates, JSON strings. All total functions: bad input gives
// nullopt / a "no" answer, never an exception.
#include <cstdint>
#include <ctime>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace cfdtiles::server {

struct Target {
  std::string_view path;   // before '?'
  std::string_view query;  // after '?', without it
};
Target split_target(std::string_view target);

// Decodes one path segment. Refuses (nullopt) a bad escape, and anything that could change
// which file or route a path names once decoded: '/', '\\', NUL and other control bytes.
std::optional<std::string> decode_segment(std::string_view raw);

// Splits an origin-form path ("/a/b/c") into decoded segments. Refuses a path that does not
// start with '/', an empty segment ("//"), "." and ".." segments (also when percent-encoded)
// and whatever decode_segment refuses. A single trailing '/' gives a last empty segment.
std::optional<std::vector<std::string>> split_path(std::string_view path);

// Value of `key` in a query string ("a=1&format=raw"), raw (not decoded); nullopt if absent.
std::optional<std::string_view> query_param(std::string_view query, std::string_view key);

// Single byte range (RFC 9110 14.1.2), inclusive bounds.
struct ByteRange {
  uint64_t first = 0;
  uint64_t last = 0;
  uint64_t length() const { return last - first + 1; }
};
enum class RangeKind { none, satisfiable, unsatisfiable };
// `none` for a missing, malformed, multi-range or non-"bytes" header: the server then sends
// the whole representation, as RFC 9110 allows.
RangeKind parse_range(std::string_view header, uint64_t size, ByteRange& out);

// If-None-Match (weak comparison: W/ prefixes ignored; "*" matches anything).
bool etag_matches_any(std::string_view header, std::string_view etag);

std::string hex64(uint64_t v);                                         // 16 lower-case hex digits
std::string quoted_etag(uint64_t hash, std::string_view suffix = {});  // "\"<hex64><suffix>\""
std::string etag_pair(uint64_t a, uint64_t b);                         // "\"<hex64 a>-<hex64 b>\""
std::string http_date(std::time_t t);                                  // IMF-fixdate: "Sun, 06 Nov 1994 08:49:37 GMT"

// Parses a non-negative decimal integer that fills all of `s` (std::from_chars: no sign,
// no spaces, no leading '+', overflow refused).
std::optional<uint64_t> parse_uint(std::string_view s);

}  // namespace cfdtiles::server
