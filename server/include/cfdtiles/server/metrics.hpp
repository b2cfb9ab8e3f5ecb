#pragma once
// Counters for /metrics (Prometheus text format 0.0.4). Lock-free: every field is a relaxed
// atomic, so recording a request costs a few uncontended increments.
#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <string_view>

namespace cfdtiles::server {

enum class Route : uint8_t {
  datasets,
  manifest,
  tile,
  geometry,
  index,
  pack,
  isosurface,
  healthz,
  metrics,
  static_file,
  options,
  error,
  count_
};
std::string_view route_name(Route r);

class Metrics {
 public:
  static constexpr std::array<int, 16> kStatuses = {200, 204, 206, 304, 400, 404, 405, 413,
                                                    414, 416, 422, 431, 500, 503, 505, 0 /* other */};
  static constexpr std::array<double, 14> kBuckets = {0.0001, 0.00025, 0.0005, 0.001, 0.0025, 0.005, 0.01,
                                                      0.025,  0.05,    0.1,    0.25,  0.5,    1.0,   2.5};

  void record(Route route, int status, uint64_t body_bytes, double seconds);
  void cache_hit() { cache_hits_.fetch_add(1, std::memory_order_relaxed); }
  void cache_miss() { cache_misses_.fetch_add(1, std::memory_order_relaxed); }
  void connection_opened() {
    open_.fetch_add(1, std::memory_order_relaxed);
    accepted_.fetch_add(1, std::memory_order_relaxed);
  }
  void connection_closed() { open_.fetch_sub(1, std::memory_order_relaxed); }
  void connection_rejected() { rejected_.fetch_add(1, std::memory_order_relaxed); }
  int64_t open_connections() const { return open_.load(std::memory_order_relaxed); }
  uint64_t cache_hits() const { return cache_hits_.load(std::memory_order_relaxed); }
  uint64_t cache_misses() const { return cache_misses_.load(std::memory_order_relaxed); }
  uint64_t requests(Route route, int status) const;

  // `extra` is appended verbatim (the cache's own gauges).
  std::string prometheus_text(std::string_view extra) const;

 private:
  static size_t status_slot(int status);
  static constexpr size_t kRoutes = static_cast<size_t>(Route::count_);
  std::array<std::array<std::atomic<uint64_t>, kStatuses.size()>, kRoutes> requests_{};
  std::array<std::atomic<uint64_t>, kBuckets.size() + 1> latency_{};  // last = +Inf
  std::atomic<uint64_t> latency_sum_us_{0}, latency_count_{0}, bytes_{0};
  std::atomic<uint64_t> cache_hits_{0}, cache_misses_{0}, accepted_{0}, rejected_{0};
  std::atomic<int64_t> open_{0};
};

}  // namespace cfdtiles::server
