#pragma once
// A tiny work loop: `threads` workers take items 0..n-1 in increasing order; the calling
// thread calls `tick` every 100 ms (progress) until all are done. The first exception stops
// the others from taking new items and is rethrown here.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cfdtiles::build {

class WorkLoop {
 public:
  // body(item) runs on a worker; `failed()` lets long bodies bail out early.
  void run(int threads, int64_t n, const std::function<void(int64_t)>& body, const std::function<void()>& tick) {
    std::atomic<int64_t> next{0};
    std::atomic<int> running{threads};
    std::vector<std::thread> workers;
    for (int t = 0; t < threads; ++t)
      workers.emplace_back([&] {
        for (;;) {
          if (failed_.load()) break;
          const int64_t i = next.fetch_add(1);
          if (i >= n) break;
          try {
            body(i);
          } catch (...) {
            std::lock_guard lock(mu_);
            if (!error_) error_ = std::current_exception();
            failed_.store(true);
          }
        }
        running.fetch_sub(1);
      });
    while (running.load() > 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      tick();
    }
    for (auto& w : workers) w.join();
    tick();
    if (error_) std::rethrow_exception(error_);
  }
  bool failed() const { return failed_.load(); }

 private:
  std::atomic<bool> failed_{false};
  std::mutex mu_;
  std::exception_ptr error_;
};

}  // namespace cfdtiles::build
