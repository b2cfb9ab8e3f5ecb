#include "cfdtiles/work_team.hpp"

#include <algorithm>
#include <chrono>
#include <stdexcept>
#include <utility>

namespace cfdtiles {

WorkTeam::WorkTeam(unsigned threads, Caller caller) : caller_(caller) {
  const unsigned workers = std::max(1u, threads) - (caller == Caller::works ? 1 : 0);
  for (unsigned t = 0; t < workers; ++t) workers_.emplace_back([this, t] { work(t + 1); });
}

WorkTeam::~WorkTeam() {
  {
    std::lock_guard lock(mu_);
    stop_ = true;
  }
  wake_.notify_all();
  for (auto& w : workers_) w.join();
}

void WorkTeam::start(size_t n, const std::function<void(size_t, size_t)>& fn, size_t min_block, size_t per_thread) {
  const size_t parts = std::max<size_t>(per_thread, 1) * threads();
  const size_t block = std::max<size_t>(std::max<size_t>(min_block, 1), (n + parts - 1) / parts);
  begin(n, block, [&fn](size_t b, size_t e, size_t) { fn(b, e); });
}

void WorkTeam::for_each(size_t n, const std::function<void(size_t, size_t)>& fn) {
  begin(n, 1, [&fn](size_t b, size_t e, size_t thread) {
    for (size_t i = b; i < e; ++i) fn(i, thread);
  });
  wait();
}

void WorkTeam::begin(size_t n, size_t block, Blocks fn) {
  // The caller's share of the loop is the point of these loops: a reporting team's caller ticks.
  if (caller_ != Caller::works) throw std::logic_error("WorkTeam: a loop the caller works in, on a team whose caller reports");
  caller_fn_ = std::move(fn);
  if (workers_.empty() || n <= block) {  // not worth waking anyone: wait() runs it
    std::lock_guard lock(mu_);
    fn_ = &caller_fn_;
    n_ = n;
    failed_.store(false);
    inline_ = true;
    return;
  }
  open(n, block, &caller_fn_);
}

void WorkTeam::open(size_t n, size_t block, const Blocks* fn) {
  std::lock_guard lock(mu_);
  fn_ = fn;
  n_ = n;
  block_ = block;
  next_.store(0);
  failed_.store(false);
  error_ = nullptr;
  open_ = true;
  ++generation_;
  wake_.notify_all();
}

void WorkTeam::wait() {
  if (inline_) {
    inline_ = false;
    try {
      (*fn_)(0, n_, 0);
    } catch (...) {
      failed_.store(true);
      fn_ = nullptr;
      throw;
    }
    fn_ = nullptr;
    return;
  }
  blocks(0);
  std::unique_lock lock(mu_);
  open_ = false;  // a worker that wakes up late does not join any more
  done_.wait(lock, [&] { return active_ == 0; });
  fn_ = nullptr;
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void WorkTeam::run_reporting(int64_t n, const std::function<void(int64_t)>& body, const std::function<void()>& tick) {
  const size_t count = static_cast<size_t>(std::max<int64_t>(n, 0));
  if (workers_.empty()) {
    failed_.store(false);
    std::exception_ptr error;
    for (size_t i = 0; i < count && !error; ++i) try {
        body(static_cast<int64_t>(i));
        tick();
      } catch (...) {
        error = std::current_exception();
        failed_.store(true);
      }
    tick();
    if (error) std::rethrow_exception(error);
    return;
  }
  const Blocks items = [&body](size_t b, size_t e, size_t) {
    for (size_t i = b; i < e; ++i) body(static_cast<int64_t>(i));
  };
  open(count, 1, &items);
  for (;;) {
    {
      std::unique_lock lock(mu_);
      // Every item is taken once the counter is past the end, and done once no worker holds one.
      if (done_.wait_for(lock, std::chrono::milliseconds(100), [&] { return active_ == 0 && next_.load() >= n_; })) {
        open_ = false;
        fn_ = nullptr;
        break;
      }
    }
    tick();
  }
  tick();
  std::lock_guard lock(mu_);
  if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
}

void WorkTeam::blocks(size_t thread) {
  try {
    for (;;) {
      const size_t b = next_.fetch_add(block_);
      if (b >= n_) return;
      (*fn_)(b, std::min(n_, b + block_), thread);
    }
  } catch (...) {
    fail(std::current_exception());
  }
}

void WorkTeam::fail(std::exception_ptr error) {
  next_.store(n_);  // the others take no more work; before the flag, so a thread that sees it stops
  failed_.store(true);
  std::lock_guard lock(mu_);
  if (!error_) error_ = std::move(error);
}

void WorkTeam::work(size_t thread) {
  size_t seen = 0;
  for (;;) {
    std::unique_lock lock(mu_);
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    if (!open_) continue;
    ++active_;
    lock.unlock();
    blocks(thread);
    lock.lock();
    if (--active_ == 0) done_.notify_all();
  }
}

}  // namespace cfdtiles
