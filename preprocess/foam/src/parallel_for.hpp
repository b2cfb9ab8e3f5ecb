#pragma once
// A fixed team of threads for the reader's data-parallel loops (face geometry of a chunk):
// run(n, fn) splits [0, n) into one contiguous part per thread, the caller's thread takes the
// first, and returns when all are done. Each part's work depends only on its indices, so the
// results are identical for every thread count. Workers are started once and sleep between
// runs (a chunk is about a millisecond of work: a thread per chunk would cost too much).
#include <algorithm>
#include <condition_variable>
#include <cstddef>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cfdtiles::foam {

class ParallelFor {
 public:
  explicit ParallelFor(unsigned threads) {
    for (unsigned t = 1; t < std::max(1u, threads); ++t) workers_.emplace_back([this, t] { work(t); });
  }
  ~ParallelFor() {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    wake_.notify_all();
    for (auto& w : workers_) w.join();
  }
  ParallelFor(const ParallelFor&) = delete;
  ParallelFor& operator=(const ParallelFor&) = delete;

  size_t threads() const { return workers_.size() + 1; }

  // fn(begin, end) for the parts of [0, n); parts below `min_part` items are not split off.
  void run(size_t n, const std::function<void(size_t, size_t)>& fn, size_t min_part = 2048) {
    size_t parts = std::clamp<size_t>(n / std::max<size_t>(min_part, 1), 1, threads());
    if (parts == 1) {
      fn(0, n);
      return;
    }
    {
      std::lock_guard lock(mu_);
      fn_ = &fn;
      n_ = n;
      parts_ = parts;
      pending_ = parts - 1;
      error_ = nullptr;
      ++generation_;
    }
    wake_.notify_all();
    std::exception_ptr mine;
    try {
      fn(0, n / parts);
    } catch (...) {
      mine = std::current_exception();
    }
    std::unique_lock lock(mu_);
    done_.wait(lock, [&] { return pending_ == 0; });
    fn_ = nullptr;
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void work(unsigned t) {
    size_t seen = 0;
    for (;;) {
      std::unique_lock lock(mu_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (t >= parts_) continue;  // this run has fewer parts than threads
      const auto* fn = fn_;
      size_t b = n_ * t / parts_, e = n_ * (t + 1) / parts_;
      lock.unlock();
      std::exception_ptr err;
      try {
        (*fn)(b, e);
      } catch (...) {
        err = std::current_exception();
      }
      lock.lock();
      if (err && !error_) error_ = err;
      if (--pending_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_, done_;
  const std::function<void(size_t, size_t)>* fn_ = nullptr;
  size_t n_ = 0, parts_ = 1, pending_ = 0, generation_ = 0;
  std::exception_ptr error_;
  bool stop_ = false;
};

}  // namespace cfdtiles::foam
