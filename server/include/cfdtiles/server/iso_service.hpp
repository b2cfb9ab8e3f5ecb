#pragma once
// Where iso-surfaces are made: worker threads of their own, so that a slow extraction never
// holds an I/O thread (tile requests on the same server keep flowing), a bounded queue of
// waiting requests, and an LRU cache of the finished files by their ETag.
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <list>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

namespace cfdtiles::server {

class IsoService {
 public:
  IsoService(int workers, size_t queue, uint64_t max_triangles, uint64_t cache_bytes);
  ~IsoService();  // stop()
  IsoService(const IsoService&) = delete;
  IsoService& operator=(const IsoService&) = delete;

  // Runs `job` on a worker; false (job dropped) when `queue` jobs already wait or after stop().
  bool submit(std::function<void()> job);
  // Finishes the jobs running, drops those waiting, joins the workers.
  void stop();

  uint64_t max_triangles() const { return max_triangles_; }

  using Bytes = std::shared_ptr<const std::string>;
  Bytes cached(const std::string& etag);
  void cache(const std::string& etag, Bytes glb);

 private:
  void work();

  const size_t queue_limit_;
  const uint64_t max_triangles_, cache_budget_;
  std::mutex mu_;
  std::condition_variable wake_;
  std::deque<std::function<void()>> queue_;
  size_t busy_ = 0;  // jobs waiting or running
  bool stopping_ = false;
  std::vector<std::thread> threads_;

  std::mutex cache_mu_;
  std::list<std::pair<std::string, Bytes>> lru_;  // most recent first
  std::unordered_map<std::string, std::list<std::pair<std::string, Bytes>>::iterator> index_;
  uint64_t cache_used_ = 0;
};

}  // namespace cfdtiles::server
