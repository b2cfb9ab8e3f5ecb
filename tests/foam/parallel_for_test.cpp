// ParallelFor (preprocess/foam/src/parallel_for.hpp): every index is run exactly once for any
// thread count, size and block size; start() lets the caller work while the workers run and
// wait() joins; the first exception reaches the caller, from a worker's block or from the
// caller's own; a Join waits for a started loop when its scope is left by an exception.
#include "parallel_for.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

namespace cfdtiles::foam {
namespace {

// Runs [0, n) and returns how many times each index was visited.
std::vector<int> visits(ParallelFor& team, size_t n, size_t min_block, size_t per_thread) {
  std::vector<std::atomic<int>> seen(n);
  team.run(
      n,
      [&](size_t b, size_t e) {
        for (size_t i = b; i < e; ++i) seen[i].fetch_add(1);
      },
      min_block, per_thread);
  std::vector<int> out(n);
  for (size_t i = 0; i < n; ++i) out[i] = seen[i].load();
  return out;
}

TEST(ParallelFor, EveryIndexRunsExactlyOnceForAnyThreadCountAndSize) {
  for (unsigned threads : {1u, 2u, 3u, 8u})
    for (size_t n : {size_t{0}, size_t{1}, size_t{7}, size_t{2048}, size_t{2049}, size_t{100000}})
      for (size_t min_block : {size_t{1}, size_t{2048}}) {
        ParallelFor team(threads);
        EXPECT_EQ(team.threads(), threads);
        // Many loops on one team: the workers sleep between them and must wake for each.
        for (int round = 0; round < 5; ++round)
          EXPECT_EQ(visits(team, n, min_block, 8), std::vector<int>(n, 1))
              << threads << " threads, n " << n << ", min block " << min_block << ", round " << round;
      }
}

TEST(ParallelFor, StartLetsTheCallerWorkWhileTheWorkersRunTheLoop) {
  ParallelFor team(2);
  std::vector<std::atomic<int>> seen(50000);
  const std::function<void(size_t, size_t)> body = [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) seen[i].fetch_add(1);
  };
  for (int round = 0; round < 20; ++round) {
    team.start(seen.size(), body, 256);
    int caller_work = 0;
    for (int i = 0; i < 1000; ++i) caller_work += i % 7;  // the caller's own work meanwhile
    team.wait();
    EXPECT_GT(caller_work, 0);
  }
  for (size_t i = 0; i < seen.size(); ++i) ASSERT_EQ(seen[i].load(), 20) << "index " << i;
}

TEST(ParallelFor, TheFirstExceptionReachesTheCaller) {
  for (unsigned threads : {1u, 2u, 4u}) {
    ParallelFor team(threads);
    const std::function<void(size_t, size_t)> failing = [](size_t b, size_t e) {
      if (b <= 5000 && 5000 < e) throw std::runtime_error("block with 5000");
    };
    EXPECT_THROW(team.run(100000, failing, 100), std::runtime_error) << threads << " threads";
    team.start(100000, failing, 100);
    EXPECT_THROW(team.wait(), std::runtime_error) << threads << " threads";
    // The team is usable afterwards.
    EXPECT_EQ(visits(team, 10000, 64, 8), std::vector<int>(10000, 1)) << threads << " threads";
  }
}

TEST(ParallelFor, JoinWaitsForAStartedLoopWhenItsScopeEndsByAnException) {
  ParallelFor team(2);
  std::atomic<int> done{0};
  const std::function<void(size_t, size_t)> body = [&](size_t b, size_t e) { done.fetch_add(static_cast<int>(e - b)); };
  try {
    team.start(100000, body, 64);
    ParallelFor::Join join(team);
    throw std::logic_error("the caller's own work failed");
  } catch (const std::logic_error&) {
  }
  // The loop finished before the exception left the scope: no block runs later.
  EXPECT_EQ(done.load(), 100000);
  EXPECT_EQ(visits(team, 1000, 1, 8), std::vector<int>(1000, 1));
}

}  // namespace
}  // namespace cfdtiles::foam
