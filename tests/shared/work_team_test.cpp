// WorkTeam (cfdtiles/work_team.hpp).
// Caller::works: every index runs exactly once for any thread count, size and block size;
// start() lets the caller work while the workers run and wait() joins; the first exception
// reaches the caller, from a worker's block or from the caller's own; a Join waits for a started
// loop when its scope is left by an exception; for_each names threads below threads().
// Caller::reports: every item runs exactly once for any thread count; the first exception
// reaches the caller and stops the other workers from taking new items; the caller ticks
// (progress) at least once, after the last item.
#include "cfdtiles/work_team.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace cfdtiles {
namespace {

// Runs [0, n) and returns how many times each index was visited.
std::vector<int> visits(WorkTeam& team, size_t n, size_t min_block, size_t per_thread) {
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

TEST(WorkTeam, EveryIndexRunsExactlyOnceForAnyThreadCountAndSize) {
  for (unsigned threads : {1u, 2u, 3u, 8u})
    for (size_t n : {size_t{0}, size_t{1}, size_t{7}, size_t{2048}, size_t{2049}, size_t{100000}})
      for (size_t min_block : {size_t{1}, size_t{2048}}) {
        WorkTeam team(threads);
        EXPECT_EQ(team.threads(), threads);
        // Many loops on one team: the workers sleep between them and must wake for each.
        for (int round = 0; round < 5; ++round)
          EXPECT_EQ(visits(team, n, min_block, 8), std::vector<int>(n, 1))
              << threads << " threads, n " << n << ", min block " << min_block << ", round " << round;
      }
}

TEST(WorkTeam, StartLetsTheCallerWorkWhileTheWorkersRunTheLoop) {
  WorkTeam team(2);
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

TEST(WorkTeam, TheFirstExceptionReachesTheCaller) {
  for (unsigned threads : {1u, 2u, 4u}) {
    WorkTeam team(threads);
    const std::function<void(size_t, size_t)> failing = [](size_t b, size_t e) {
      if (b <= 5000 && 5000 < e) throw std::runtime_error("block with 5000");
    };
    EXPECT_THROW(team.run(100000, failing, 100), std::runtime_error) << threads << " threads";
    EXPECT_TRUE(team.failed());
    team.start(100000, failing, 100);
    EXPECT_THROW(team.wait(), std::runtime_error) << threads << " threads";
    // The team is usable afterwards.
    EXPECT_EQ(visits(team, 10000, 64, 8), std::vector<int>(10000, 1)) << threads << " threads";
    EXPECT_FALSE(team.failed());
  }
}

TEST(WorkTeam, JoinWaitsForAStartedLoopWhenItsScopeEndsByAnException) {
  WorkTeam team(2);
  std::atomic<int> done{0};
  const std::function<void(size_t, size_t)> body = [&](size_t b, size_t e) { done.fetch_add(static_cast<int>(e - b)); };
  try {
    team.start(100000, body, 64);
    WorkTeam::Join join(team);
    throw std::logic_error("the caller's own work failed");
  } catch (const std::logic_error&) {
  }
  // The loop finished before the exception left the scope: no block runs later.
  EXPECT_EQ(done.load(), 100000);
  EXPECT_EQ(visits(team, 1000, 1, 8), std::vector<int>(1000, 1));
}

TEST(WorkTeam, ForEachRunsEveryItemOnceOnAThreadBelowThreads) {
  for (unsigned threads : {1u, 2u, 5u})
    for (size_t n : {size_t{0}, size_t{1}, size_t{3}, size_t{1000}}) {
      WorkTeam team(threads);
      std::vector<std::atomic<int>> seen(n);
      std::atomic<size_t> highest{0};
      team.for_each(n, [&](size_t i, size_t thread) {
        seen[i].fetch_add(1);
        for (size_t h = highest.load(); thread > h && !highest.compare_exchange_weak(h, thread);) {
        }
      });
      for (size_t i = 0; i < n; ++i) EXPECT_EQ(seen[i].load(), 1) << "item " << i;
      EXPECT_LT(highest.load(), team.threads()) << threads << " threads, n " << n;
    }
}

TEST(WorkTeam, EveryItemRunsOnceAndTheLastTickSeesThemAll) {
  for (unsigned threads : {1u, 2u, 5u})
    for (int64_t n : {int64_t{0}, int64_t{1}, int64_t{3}, int64_t{1000}}) {
      std::vector<std::atomic<int>> seen(static_cast<size_t>(n));
      std::atomic<int64_t> done{0};
      int ticks = 0;
      int64_t done_at_last_tick = -1;
      WorkTeam team(threads, WorkTeam::Caller::reports);
      EXPECT_EQ(team.threads(), threads);
      team.run_reporting(
          n,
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
      EXPECT_FALSE(team.failed());
    }
}

TEST(WorkTeam, TheFirstExceptionStopsTheOthersAndReachesTheReportingCaller) {
  std::atomic<int64_t> started{0};
  WorkTeam team(2, WorkTeam::Caller::reports);
  EXPECT_THROW(team.run_reporting(
                   100000,
                   [&](int64_t i) {
                     started.fetch_add(1);
                     if (i == 10) throw std::runtime_error("item 10");
                     // Items are handed out in order: a worker past item 10 waits until the
                     // failure is seen, so a loaded machine cannot let it run through them all.
                     const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
                     while (i > 10 && !team.failed() && std::chrono::steady_clock::now() < until)
                       std::this_thread::yield();
                   },
                   [] {}),
               std::runtime_error);
  EXPECT_TRUE(team.failed());
  // The other worker may finish the item it holds, but takes no new one once the flag is up.
  EXPECT_LT(started.load(), 100000);
}

TEST(WorkTeam, ATeamWithoutWorkersRunsReportingItemsOnTheCaller) {
  WorkTeam team(1);  // the caller works: no worker thread to take the items
  std::vector<int> order;
  int ticks = 0;
  team.run_reporting(4, [&](int64_t i) { order.push_back(static_cast<int>(i)); }, [&] { ++ticks; });
  EXPECT_EQ(order, (std::vector<int>{0, 1, 2, 3}));
  EXPECT_GE(ticks, 1);
  EXPECT_THROW(team.run_reporting(
                   4, [](int64_t i) { if (i == 1) throw std::runtime_error("item 1"); }, [] {}),
               std::runtime_error);
  EXPECT_TRUE(team.failed());
}

TEST(WorkTeam, AReportingTeamRefusesLoopsTheCallerWorksIn) {
  WorkTeam team(2, WorkTeam::Caller::reports);
  EXPECT_THROW(team.run(10, [](size_t, size_t) {}), std::logic_error);
  EXPECT_THROW(team.for_each(10, [](size_t, size_t) {}), std::logic_error);
}

}  // namespace
}  // namespace cfdtiles
