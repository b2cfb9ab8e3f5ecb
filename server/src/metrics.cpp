#include "cfdtiles/server/metrics.hpp"

#include <cstdio>

namespace cfdtiles::server {

std::string_view route_name(Route r) {
  switch (r) {
    case Route::datasets:
      return "datasets";
    case Route::manifest:
      return "manifest";
    case Route::tile:
      return "tile";
    case Route::geometry:
      return "geometry";
    case Route::index:
      return "index";
    case Route::pack:
      return "pack";
    case Route::isosurface:
      return "isosurface";
    case Route::healthz:
      return "healthz";
    case Route::metrics:
      return "metrics";
    case Route::static_file:
      return "static";
    case Route::options:
      return "options";
    case Route::error:
      return "error";
    case Route::count_:
      break;
  }
  return "unknown";
}

size_t Metrics::status_slot(int status) {
  for (size_t i = 0; i + 1 < kStatuses.size(); ++i)
    if (kStatuses[i] == status) return i;
  return kStatuses.size() - 1;
}

void Metrics::record(Route route, int status, uint64_t body_bytes, double seconds) {
  requests_[static_cast<size_t>(route)][status_slot(status)].fetch_add(1, std::memory_order_relaxed);
  bytes_.fetch_add(body_bytes, std::memory_order_relaxed);
  size_t b = 0;
  while (b < kBuckets.size() && seconds > kBuckets[b]) ++b;
  latency_[b].fetch_add(1, std::memory_order_relaxed);
  latency_sum_us_.fetch_add(static_cast<uint64_t>(seconds * 1e6), std::memory_order_relaxed);
  latency_count_.fetch_add(1, std::memory_order_relaxed);
}

uint64_t Metrics::requests(Route route, int status) const {
  return requests_[static_cast<size_t>(route)][status_slot(status)].load(std::memory_order_relaxed);
}

std::string Metrics::prometheus_text(std::string_view extra) const {
  std::string out;
  char line[256];
  out += "# HELP cfdtiles_requests_total HTTP requests answered, by route and status.\n";
  out += "# TYPE cfdtiles_requests_total counter\n";
  for (size_t r = 0; r < kRoutes; ++r) {
    for (size_t s = 0; s < kStatuses.size(); ++s) {
      const uint64_t n = requests_[r][s].load(std::memory_order_relaxed);
      if (n == 0) continue;
      const std::string status = kStatuses[s] ? std::to_string(kStatuses[s]) : "other";
      std::snprintf(line, sizeof line, "cfdtiles_requests_total{route=\"%s\",status=\"%s\"} %llu\n",
                    std::string(route_name(static_cast<Route>(r))).c_str(), status.c_str(),
                    static_cast<unsigned long long>(n));
      out += line;
    }
  }
  auto counter = [&](const char* name, const char* help, const char* type, unsigned long long v) {
    std::snprintf(line, sizeof line, "# HELP %s %s\n# TYPE %s %s\n%s %llu\n", name, help, name, type, name, v);
    out += line;
  };
  counter("cfdtiles_response_body_bytes_total", "Response body bytes sent.", "counter", bytes_.load());
  counter("cfdtiles_cache_hits_total", "Tile cache hits.", "counter", cache_hits_.load());
  counter("cfdtiles_cache_misses_total", "Tile cache misses.", "counter", cache_misses_.load());
  counter("cfdtiles_connections_accepted_total", "TCP connections accepted.", "counter", accepted_.load());
  counter("cfdtiles_connections_rejected_total", "Connections answered 503 at the connection cap.", "counter",
          rejected_.load());
  counter("cfdtiles_open_connections", "Connections open now.", "gauge",
          static_cast<unsigned long long>(std::max<int64_t>(0, open_.load())));

  out += "# HELP cfdtiles_request_duration_seconds Time from a complete request header to the last byte written.\n";
  out += "# TYPE cfdtiles_request_duration_seconds histogram\n";
  unsigned long long cumulative = 0;
  for (size_t b = 0; b <= kBuckets.size(); ++b) {
    cumulative += latency_[b].load(std::memory_order_relaxed);
    if (b < kBuckets.size())
      std::snprintf(line, sizeof line, "cfdtiles_request_duration_seconds_bucket{le=\"%g\"} %llu\n", kBuckets[b],
                    cumulative);
    else
      std::snprintf(line, sizeof line, "cfdtiles_request_duration_seconds_bucket{le=\"+Inf\"} %llu\n", cumulative);
    out += line;
  }
  std::snprintf(
      line, sizeof line, "cfdtiles_request_duration_seconds_sum %.6f\ncfdtiles_request_duration_seconds_count %llu\n",
      static_cast<double>(latency_sum_us_.load()) / 1e6, static_cast<unsigned long long>(latency_count_.load()));
  out += line;
  out += extra;
  return out;
}

}  // namespace cfdtiles::server
