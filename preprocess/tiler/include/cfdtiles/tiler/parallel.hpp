#pragma once
// A tiny work loop: `threads` workers take items 0..n-1 in increasing order; the calling
// thread calls `tick` every 100 ms (progress) until all are done, and returns as soon as the
// last worker ends (it waits on a condition variable, not in 100 ms sleeps: a phase would
// otherwise end on the next tick, about 50 ms late on average, per phase). The first
// exception stops the others from taking new items and is rethrown here.
#include <atomic>
#include <chrono>
#include <condition_variable>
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
    int running = threads;  // guarded by mu_
    std::condition_variable ended;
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
        std::lock_guard lock(mu_);
        if (--running == 0) ended.notify_one();
      });
    for (;;) {
      {
        std::unique_lock lock(mu_);
        if (ended.wait_for(lock, std::chrono::milliseconds(100), [&] { return running == 0; })) break;
      }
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
