#pragma once
// A PieceReader that reads ahead on its own thread: while the bin pass bins one chunk, the
// next ones are parsed, their centres computed and their values read. The chunks and their
// order are the inner reader's, so the output does not change; only the read and the binning
// overlap (on 2 cores the read was ~75% of the bin pass and ran alone).
//
// At most kDepth chunks wait (the memory plan counts them: memory_plan.cpp). An exception of
// the inner reader reaches the caller from the next() that would have returned its chunk.
// Destruction stops the thread after the chunk it is reading.
#include <condition_variable>
#include <deque>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>

#include "cfdtiles/tiler/cell_source.hpp"

namespace cfdtiles::build {

class PrefetchReader : public PieceReader {
 public:
  static constexpr size_t kDepth = 2;

  PrefetchReader(std::unique_ptr<PieceReader> inner, size_t max_cells)
      : inner_(std::move(inner)), max_cells_(max_cells), thread_([this] { produce(); }) {}

  ~PrefetchReader() override {
    {
      std::lock_guard lock(mu_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }

  // max_cells must be the value given to the constructor (the chunks are read before asked).
  bool next(CellChunk& chunk, size_t /*max_cells*/) override {
    std::unique_lock lock(mu_);
    changed_.wait(lock, [&] { return !ready_.empty() || done_; });
    if (ready_.empty()) {
      if (error_) std::rethrow_exception(error_);
      return false;
    }
    std::swap(chunk, ready_.front());
    spare_.push_back(std::move(ready_.front()));  // the caller's old buffers, reused
    ready_.pop_front();
    changed_.notify_all();
    return true;
  }

 private:
  void produce() {
    for (;;) {
      CellChunk c;
      {
        std::unique_lock lock(mu_);
        changed_.wait(lock, [&] { return stop_ || ready_.size() < kDepth; });
        if (stop_) break;
        if (!spare_.empty()) {
          c = std::move(spare_.back());
          spare_.pop_back();
        }
      }
      bool more = false;
      std::exception_ptr err;
      try {
        more = inner_->next(c, max_cells_);
      } catch (...) {
        err = std::current_exception();
      }
      std::lock_guard lock(mu_);
      if (more) {
        ready_.push_back(std::move(c));
      } else {
        error_ = err;
        break;
      }
      changed_.notify_all();
    }
    std::lock_guard lock(mu_);
    done_ = true;
    changed_.notify_all();
  }

  std::unique_ptr<PieceReader> inner_;
  size_t max_cells_;
  std::mutex mu_;
  std::condition_variable changed_;
  std::deque<CellChunk> ready_;
  std::deque<CellChunk> spare_;
  std::exception_ptr error_;
  bool stop_ = false;
  bool done_ = false;
  std::thread thread_;  // last: starts after every other member exists
};

}  // namespace cfdtiles::build
