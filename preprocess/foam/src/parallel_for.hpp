#pragma once
// A fixed team of threads for the reader's data-parallel loops (face geometry of a chunk, the
// cells of a range): run(n, fn) splits [0, n) into blocks that the caller's thread and the
// workers take in turn, and returns when all are done. Each part's work depends only on its indices, so the
// results are identical for every thread count. Workers are started once and sleep between
// runs (a chunk is about a millisecond of work: a thread per chunk would cost too much).
#include <algorithm>
#include <atomic>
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
    for (unsigned t = 1; t < std::max(1u, threads); ++t) workers_.emplace_back([this] { work(); });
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

  // fn(begin, end) over blocks of [0, n): about `per_thread` blocks per thread, at least
  // `min_block` items each (per_thread 1 where each block costs a pass over shared data). Blocks are handed out
  // one at a time (an atomic counter), so a thread that is descheduled (a busy machine) does
  // not hold the others up: the caller's thread alone can finish the whole loop.
  void run(size_t n, const std::function<void(size_t, size_t)>& fn, size_t min_block = 2048, size_t per_thread = 8) {
    start(n, fn, min_block, per_thread);
    wait();
  }

  // run() in two halves, so the caller can do other work while the workers start on the loop:
  // start() hands the blocks to the workers and returns at once; wait() makes the caller take
  // the blocks still left, then returns when all are done (rethrowing the first exception).
  // `fn` must live until wait(); every start() needs its wait(), even when unwinding (Join).
  void start(size_t n, const std::function<void(size_t, size_t)>& fn, size_t min_block = 2048, size_t per_thread = 8) {
    const size_t parts = std::max<size_t>(per_thread, 1) * threads();
    const size_t block = std::max<size_t>(std::max<size_t>(min_block, 1), (n + parts - 1) / parts);
    std::lock_guard lock(mu_);
    fn_ = &fn;
    n_ = n;
    block_ = block;
    next_.store(0);
    error_ = nullptr;
    inline_ = workers_.empty() || n <= block;  // not worth waking anyone: wait() runs it
    if (inline_) return;
    open_ = true;
    ++generation_;
    wake_.notify_all();
  }
  void wait() {
    std::exception_ptr mine = blocks();
    std::unique_lock lock(mu_);
    open_ = false;  // a worker that wakes up late does not join any more
    done_.wait(lock, [&] { return active_ == 0; });
    fn_ = nullptr;
    inline_ = false;
    if (mine) std::rethrow_exception(mine);
    if (error_) std::rethrow_exception(error_);
  }
  // Waits for a started loop when the scope ends (also when it ends by an exception, which the
  // loop's own error then does not replace).
  class Join {
   public:
    explicit Join(ParallelFor& team) : team_(team) {}
    ~Join() {
      if (!joined_) try {
          team_.wait();
        } catch (...) {
        }
    }
    void wait() {
      joined_ = true;
      team_.wait();
    }

   private:
    ParallelFor& team_;
    bool joined_ = false;
  };

 private:
  // Runs blocks until none is left; the first exception stops this thread's share.
  std::exception_ptr blocks() {
    if (inline_) {
      try {
        (*fn_)(0, n_);
        return nullptr;
      } catch (...) {
        return std::current_exception();
      }
    }
    try {
      for (;;) {
        size_t b = next_.fetch_add(block_);
        if (b >= n_) return nullptr;
        (*fn_)(b, std::min(n_, b + block_));
      }
    } catch (...) {
      next_.store(n_);  // the others stop too
      return std::current_exception();
    }
  }

  void work() {
    size_t seen = 0;
    for (;;) {
      std::unique_lock lock(mu_);
      wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
      if (!open_) continue;
      ++active_;
      lock.unlock();
      std::exception_ptr err = blocks();
      lock.lock();
      if (err && !error_) error_ = err;
      if (--active_ == 0) done_.notify_one();
    }
  }

  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_, done_;
  const std::function<void(size_t, size_t)>* fn_ = nullptr;
  size_t n_ = 0, block_ = 1, generation_ = 0, active_ = 0;
  std::atomic<size_t> next_{0};
  bool open_ = false;
  bool inline_ = false;  // this loop runs on the caller alone, in one piece
  std::exception_ptr error_;
  bool stop_ = false;
};

}  // namespace cfdtiles::foam
