#include "cfdtiles/server/config.hpp"

#include <charconv>
#include <cmath>

#include "cfdtiles/server/http_util.hpp"

namespace cfdtiles::server {

std::optional<uint64_t> parse_size(std::string_view s) {
  size_t digits = 0;
  while (digits < s.size() && s[digits] >= '0' && s[digits] <= '9') ++digits;
  const auto n = parse_uint(s.substr(0, digits));
  if (!n) return std::nullopt;
  std::string_view unit = s.substr(digits);
  if (unit == "B" || unit.empty()) return *n;
  int shift = 0;
  switch (unit.front()) {
    case 'k':
    case 'K':
      shift = 10;
      break;
    case 'm':
    case 'M':
      shift = 20;
      break;
    case 'g':
    case 'G':
      shift = 30;
      break;
    case 't':
    case 'T':
      shift = 40;
      break;
    default:
      return std::nullopt;
  }
  unit.remove_prefix(1);
  if (!unit.empty() && unit != "B" && unit != "iB") return std::nullopt;
  if (*n > (UINT64_MAX >> shift)) return std::nullopt;
  return *n << shift;
}

std::string usage() {
  return "usage: cfdtiles-serve (--data DIR | --data NAME=DIR | --data-root DIR)... [options]\n"
         "Serves preprocessed cfdtiles datasets (and the web client) over HTTP.\n"
         "  --data DIR|NAME=DIR     dataset directory (named after the directory, or NAME); repeatable\n"
         "  --data-root DIR         every subdirectory holding a manifest.json is a dataset named after it\n"
         "                          (hidden ones and *.tmp-* skipped); watched: datasets published,\n"
         "                          rebuilt or removed there are served or dropped within 2 s; repeatable\n"
         "A dataset that is damaged or unreadable is listed as unavailable and answers 503; the\n"
         "others are served. Datasets given with --data are watched too (rebuilt with --force).\n"
         "  --bind ADDR             address to listen on (default 127.0.0.1)\n"
         "  --port N                TCP port (default 8080; 0 picks a free one)\n"
         "  --threads N             I/O threads (default: hardware threads)\n"
         "  --cache SIZE            tile cache budget, e.g. 256M, 2G (default 256M; 0 disables)\n"
         "  --web DIR               serve the web client from DIR at /\n"
         "  --access-log FILE|-     one line per request (method target status bytes us)\n"
         "  --max-connections N     open connections before new ones get 503 (default 1024)\n"
         "  --timeout SECONDS       request header read / keep-alive idle / write progress timeout (default 10)\n"
         "  --max-header-bytes N    request line + headers limit (default 8192)\n"
         "  --shutdown-grace SECONDS  time in-flight responses get after SIGINT/SIGTERM (default 10)\n"
         "  --iso-workers N         iso-surface extraction threads, apart from the I/O threads (default 2)\n"
         "  --iso-queue N           iso-surface requests waiting for a worker before 503 (default 16)\n"
         "  --iso-max-triangles N   estimated or actual triangles over this get 422 (default 10000000)\n"
         "  --iso-cache SIZE        cache of finished iso-surface files (default 256M; 0 disables)\n"
         "Prints \"listening on http://HOST:PORT/\" once ready.\n";
}

namespace {
std::optional<double> parse_seconds(std::string_view s) {
  double v = 0;
  auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc{} || end != s.data() + s.size() || !std::isfinite(v) || v <= 0 || v > 86400) return std::nullopt;
  return v;
}
}  // namespace

std::optional<Config> parse_args(const std::vector<std::string>& args, std::string& error) {
  Config c;
  for (size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (a == "-h" || a == "--help") {
      c.help = true;
      return c;
    }
    if (i + 1 >= args.size()) {
      error = a.rfind("--", 0) == 0 ? a + ": missing value" : "unexpected argument '" + a + "'";
      return std::nullopt;
    }
    const std::string& v = args[++i];
    auto bad = [&](const char* what) {
      error = a + " " + v + ": " + what;
      return std::nullopt;
    };
    if (a == "--data") {
      auto spec = parse_dataset_spec(v, error);
      if (!spec) return std::nullopt;
      c.datasets.push_back(std::move(*spec));
    } else if (a == "--data-root") {
      if (v.empty()) return bad("expected a directory");
      c.data_roots.push_back(v);
    } else if (a == "--bind") {
      c.bind = v;
    } else if (a == "--port") {
      auto p = parse_uint(v);
      if (!p || *p > 65535) return bad("expected a port number 0-65535");
      c.port = static_cast<uint16_t>(*p);
    } else if (a == "--threads") {
      auto t = parse_uint(v);
      if (!t || *t < 1 || *t > 256) return bad("expected 1-256");
      c.threads = static_cast<int>(*t);
    } else if (a == "--cache") {
      auto s = parse_size(v);
      if (!s) return bad("expected a size such as 256M or 2G");
      c.cache_bytes = *s;
    } else if (a == "--web") {
      c.web = v;
    } else if (a == "--access-log") {
      c.access_log = v;
    } else if (a == "--max-connections") {
      auto n = parse_uint(v);
      if (!n || *n < 1 || *n > 1000000) return bad("expected 1-1000000");
      c.max_connections = static_cast<size_t>(*n);
    } else if (a == "--timeout") {
      auto s = parse_seconds(v);
      if (!s) return bad("expected seconds > 0");
      c.timeout_s = *s;
    } else if (a == "--max-header-bytes") {
      auto n = parse_uint(v);
      if (!n || *n < 256 || *n > (1u << 20)) return bad("expected 256 to 1048576");
      c.max_header_bytes = static_cast<size_t>(*n);
    } else if (a == "--shutdown-grace") {
      auto s = parse_seconds(v);
      if (!s) return bad("expected seconds > 0");
      c.shutdown_grace_s = *s;
    } else if (a == "--iso-workers") {
      auto n = parse_uint(v);
      if (!n || *n < 1 || *n > 256) return bad("expected 1-256");
      c.iso_workers = static_cast<int>(*n);
    } else if (a == "--iso-queue") {
      auto n = parse_uint(v);
      if (!n || *n > 100000) return bad("expected 0-100000");
      c.iso_queue = static_cast<size_t>(*n);
    } else if (a == "--iso-max-triangles") {
      auto n = parse_uint(v);
      if (!n || *n < 1 || *n > 1'000'000'000) return bad("expected 1-1000000000");
      c.iso_max_triangles = *n;
    } else if (a == "--iso-cache") {
      auto sz = parse_size(v);
      if (!sz) return bad("expected a size such as 256M or 2G");
      c.iso_cache_bytes = *sz;
    } else {
      error = "unknown option '" + a + "' (see --help)";
      return std::nullopt;
    }
  }
  if (c.datasets.empty() && c.data_roots.empty()) {
    error = "at least one --data DIR or --data-root DIR is needed (see --help)";
    return std::nullopt;
  }
  for (size_t i = 0; i < c.datasets.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (c.datasets[i].name == c.datasets[j].name) {
        error = "--data " + c.datasets[i].dir.string() + ": dataset name '" + c.datasets[i].name +
                "' used twice (use --data name=DIR)";
        return std::nullopt;
      }
  return c;
}

}  // namespace cfdtiles::server
