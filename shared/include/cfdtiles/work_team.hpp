#pragma once
// The one thread team of every parallel loop (the reader's millisecond loops, the builder's
// passes, isosurface extraction). Its threads are started once and sleep between loops (a
// reader chunk is about a millisecond of work: a thread per loop would cost too much). The
// constructor says what the calling thread does while a loop runs:
//  - Caller::works: the caller is one of the `threads` and takes blocks of the loop like the
//    workers (run, start/wait, for_each);
//  - Caller::reports: `threads` workers take the items and the caller calls `tick` every
//    100 ms (progress, cancellation) until they are done (run_reporting).
// Work is handed out in increasing order, one block (or item) at a time from an atomic counter,
// so a thread that is descheduled (a busy machine) does not hold the others up. Each part's
// work depends only on its indices, so results are identical for every thread count. The first
// exception stops the others from taking new work and is rethrown to the caller.
#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace cfdtiles {

class WorkTeam {
 public:
  enum class Caller { works, reports };

  explicit WorkTeam(unsigned threads, Caller caller = Caller::works);
  ~WorkTeam();
  WorkTeam(const WorkTeam&) = delete;
  WorkTeam& operator=(const WorkTeam&) = delete;

  // The threads that run a loop's work (the caller among them where it works).
  size_t threads() const { return workers_.size() + (caller_ == Caller::works ? 1 : 0); }

  // The loops below are for Caller::works teams (a reporting team throws std::logic_error).
  // fn(begin, end) over blocks of [0, n): about `per_thread` blocks per thread, at least
  // `min_block` items each (per_thread 1 where each block costs a pass over shared data).
  void run(size_t n, const std::function<void(size_t, size_t)>& fn, size_t min_block = 2048, size_t per_thread = 8) {
    start(n, fn, min_block, per_thread);
    wait();
  }

  // run() in two halves, so the caller can do other work while the workers start on the loop:
  // start() hands the blocks to the workers and returns at once; wait() makes the caller take
  // the blocks still left, then returns when all are done (rethrowing the first exception).
  // `fn` must live until wait(); every start() needs its wait(), even when unwinding (Join).
  void start(size_t n, const std::function<void(size_t, size_t)>& fn, size_t min_block = 2048, size_t per_thread = 8);
  void wait();

  // fn(i, thread) for each i in [0, n), one item at a time; `thread` (below threads()) names
  // the thread running it, for per-thread scratch (the caller is 0).
  void for_each(size_t n, const std::function<void(size_t, size_t)>& fn);

  // body(item) for items 0..n-1 on the workers while the caller calls tick() every 100 ms and
  // once more after the last item; returns as soon as the last item ends (a condition
  // variable, not 100 ms sleeps: a phase would otherwise end about 50 ms late on average).
  // `failed()` lets long bodies bail out early. A team without workers (Caller::works, one
  // thread) runs the items on the caller, ticking after each.
  void run_reporting(int64_t n, const std::function<void(int64_t)>& body, const std::function<void()>& tick);

  // Whether the current (or last) loop has failed.
  bool failed() const { return failed_.load(); }

  // Waits for a started loop when the scope ends (also when it ends by an exception, which the
  // loop's own error then does not replace).
  class Join {
   public:
    explicit Join(WorkTeam& team) : team_(team) {}
    ~Join() {
      if (!joined_) try {
          team_.wait();
        } catch (...) {
        }
    }
    Join(const Join&) = delete;
    Join& operator=(const Join&) = delete;
    void wait() {
      joined_ = true;
      team_.wait();
    }

   private:
    WorkTeam& team_;
    bool joined_ = false;
  };

 private:
  // The loop in hand: fn(begin, end, thread) over blocks of [0, n).
  using Blocks = std::function<void(size_t, size_t, size_t)>;
  void begin(size_t n, size_t block, Blocks fn);  // a loop the caller works in
  void open(size_t n, size_t block, const Blocks* fn);
  void blocks(size_t thread);
  void fail(std::exception_ptr error);
  void work(size_t thread);

  const Caller caller_;
  std::vector<std::thread> workers_;
  std::mutex mu_;
  std::condition_variable wake_, done_;
  Blocks caller_fn_;  // the blocks of a loop the caller works in, held until wait()
  const Blocks* fn_ = nullptr;
  size_t n_ = 0, block_ = 1, generation_ = 0, active_ = 0;
  std::atomic<size_t> next_{0};
  std::atomic<bool> failed_{false};
  bool open_ = false;
  bool inline_ = false;  // this loop runs on the caller alone, in one piece
  std::exception_ptr error_;
  bool stop_ = false;
};

}  // namespace cfdtiles
