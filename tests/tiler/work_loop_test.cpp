// WorkLoop (cfdtiles/tiler/parallel.hpp): every item runs exactly once for any thread count;
// the first exception reaches the caller and stops the other workers from taking new items;
// the caller ticks (progress) at least once, after the last item.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <stdexcept>
#include <vector>

#include "cfdtiles/tiler/parallel.hpp"

namespace cfdtiles::build {
namespace {

TEST(WorkLoop, EveryItemRunsOnceAndTheLastTickSeesThemAll) {
  for (int threads : {1, 2, 5})
    for (int64_t n : {int64_t{0}, int64_t{1}, int64_t{3}, int64_t{1000}}) {
      std::vector<std::atomic<int>> seen(static_cast<size_t>(n));
      std::atomic<int64_t> done{0};
      int ticks = 0;
      int64_t done_at_last_tick = -1;
      WorkLoop loop;
      loop.run(
          threads, n,
          [&](int64_t i) {
            seen[static_cast<size_t>(i)].fetch_add(1);
            done.fetch_add(1);
          },
          [&] {
            ++ticks;
            done_at_last_tick = done.load();
          });
      for (int64_t i = 0; i < n; ++i) EXPECT_EQ(seen[static_cast<size_t>(i)].load(), 1) << "item " << i;
      EXPECT_GE(ticks, 1);
      EXPECT_EQ(done_at_last_tick, n) << threads << " threads";
      EXPECT_FALSE(loop.failed());
    }
}

TEST(WorkLoop, TheFirstExceptionStopsTheOthersAndReachesTheCaller) {
  std::atomic<int64_t> started{0};
  WorkLoop loop;
  EXPECT_THROW(loop.run(
                   2, 100000,
                   [&](int64_t i) {
                     started.fetch_add(1);
                     if (i == 10) throw std::runtime_error("item 10");
                     // Items are handed out in order: a worker past item 10 waits until the
                     // failure is seen, so a loaded machine cannot let it run through them all.
                     const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
                     while (i > 10 && !loop.failed() && std::chrono::steady_clock::now() < until)
                       std::this_thread::yield();
                   },
                   [] {}),
               std::runtime_error);
  EXPECT_TRUE(loop.failed());
  // The other worker may finish the item it holds, but takes no new one once the flag is up.
  EXPECT_LT(started.load(), 100000);
}

}  // namespace
}  // namespace cfdtiles::build
