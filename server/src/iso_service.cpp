#include "cfdtiles/server/iso_service.hpp"

namespace cfdtiles::server {

IsoService::IsoService(int workers, size_t queue, uint64_t max_triangles, uint64_t cache_bytes)
    : queue_limit_(queue), max_triangles_(max_triangles), cache_budget_(cache_bytes) {
  for (int i = 0; i < std::max(1, workers); ++i) threads_.emplace_back([this] { work(); });
}

IsoService::~IsoService() { stop(); }

bool IsoService::submit(std::function<void()> job) {
  {
    std::lock_guard lock(mu_);
    if (stopping_ || busy_ >= queue_limit_ + threads_.size()) return false;
    ++busy_;
    queue_.push_back(std::move(job));
  }
  wake_.notify_one();
  return true;
}

void IsoService::stop() {
  {
    std::lock_guard lock(mu_);
    if (stopping_ && threads_.empty()) return;
    stopping_ = true;
    queue_.clear();
  }
  wake_.notify_all();
  for (auto& t : threads_) t.join();
  threads_.clear();
}

void IsoService::work() {
  for (;;) {
    std::function<void()> job;
    {
      std::unique_lock lock(mu_);
      wake_.wait(lock, [&] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      job = std::move(queue_.front());
      queue_.pop_front();
    }
    job();
    std::lock_guard lock(mu_);
    --busy_;
  }
}

IsoService::Bytes IsoService::cached(const std::string& etag) {
  std::lock_guard lock(cache_mu_);
  auto it = index_.find(etag);
  if (it == index_.end()) return nullptr;
  lru_.splice(lru_.begin(), lru_, it->second);
  return it->second->second;
}

void IsoService::cache(const std::string& etag, Bytes glb) {
  if (!glb || glb->size() > cache_budget_) return;
  std::lock_guard lock(cache_mu_);
  if (index_.count(etag)) return;
  lru_.emplace_front(etag, glb);
  index_[etag] = lru_.begin();
  cache_used_ += glb->size();
  while (cache_used_ > cache_budget_) {
    cache_used_ -= lru_.back().second->size();
    index_.erase(lru_.back().first);
    lru_.pop_back();
  }
}

}  // namespace cfdtiles::server
