// The LRU tile cache's budget and eviction order, and the command line.
#include <gtest/gtest.h>

#include <thread>

#include "cfdtiles/byte_size.hpp"
#include "cfdtiles/server/config.hpp"
#include "cfdtiles/server/tile_cache.hpp"

namespace {

using namespace cfdtiles;
using namespace cfdtiles::server;

SharedBytes bytes(size_t n) { return std::make_shared<const std::vector<uint8_t>>(n, uint8_t{7}); }
CacheKey key(uint32_t region) { return CacheKey{0, TileKey{0, region, 0, 0}, false}; }

TEST(TileCache, EvictsLeastRecentlyUsedWithinBudget) {
  TileCache cache(4 * (1000 + 160), 1);  // one shard: exact LRU order
  for (uint32_t r = 0; r < 4; ++r) cache.put(key(r), bytes(1000));
  EXPECT_EQ(cache.entries(), 4u);
  ASSERT_TRUE(cache.get(key(0)));  // 0 is now the most recent
  cache.put(key(4), bytes(1000));  // evicts 1, the least recent
  EXPECT_TRUE(cache.get(key(0)));
  EXPECT_FALSE(cache.get(key(1)));
  EXPECT_TRUE(cache.get(key(4)));
  EXPECT_LE(cache.bytes(), cache.budget());
  cache.put(key(9), bytes(100000));  // bigger than the budget: not kept
  EXPECT_FALSE(cache.get(key(9)));
  EXPECT_FALSE(cache.get(CacheKey{0, TileKey{0, 0, 0, 0}, true}));  // raw is another entry
}

TEST(TileCache, ZeroBudgetKeepsNothingAndThreadsAgree) {
  TileCache none(0);
  none.put(key(1), bytes(10));
  EXPECT_FALSE(none.get(key(1)));
  TileCache cache(1 << 20);
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&cache, t] {
      for (uint32_t i = 0; i < 2000; ++i) {
        cache.put(key(i % 300 + static_cast<uint32_t>(t)), bytes(3000));
        cache.get(key(i % 301));
      }
    });
  for (auto& th : threads) th.join();
  EXPECT_LE(cache.bytes(), cache.budget());
  EXPECT_GT(cache.entries(), 0u);
}

TEST(Config, Sizes) {
  EXPECT_EQ(parse_byte_size("256M").value(), 256ull << 20);
  EXPECT_EQ(parse_byte_size("2G").value(), 2ull << 30);
  EXPECT_EQ(parse_byte_size("64k").value(), 64ull << 10);
  EXPECT_EQ(parse_byte_size("1MiB").value(), 1ull << 20);
  EXPECT_EQ(parse_byte_size("4096").value(), 4096u);
  EXPECT_EQ(parse_byte_size("0").value(), 0u);
  for (const char* bad : {"", "M", "-1M", "1X", "1.5G", "99999999999999T"}) EXPECT_FALSE(parse_byte_size(bad)) << bad;
}

TEST(Config, Arguments) {
  std::string error;
  auto c = parse_args({"--data", "/d/wind", "--data", "x=/d/y", "--port", "0", "--threads", "2", "--cache", "1G",
                       "--timeout", "0.5", "--max-connections", "10", "--web", "/w", "--access-log", "-"},
                      error);
  ASSERT_TRUE(c) << error;
  EXPECT_EQ(c->datasets.size(), 2u);
  EXPECT_EQ(c->datasets[1].name, "x");
  EXPECT_EQ(c->port, 0);
  EXPECT_EQ(c->threads, 2);
  EXPECT_EQ(c->cache_bytes, 1ull << 30);
  EXPECT_DOUBLE_EQ(c->timeout_s, 0.5);
  EXPECT_EQ(c->max_connections, 10u);
  EXPECT_EQ(c->web, "/w");
  EXPECT_EQ(c->access_log, "-");
  for (auto bad : std::vector<std::vector<std::string>>{{},
                                                        {"--port", "70000", "--data", "/d"},
                                                        {"--data"},
                                                        {"--data", "/d", "--threads", "0"},
                                                        {"--data", "/d", "--timeout", "-1"},
                                                        {"--data", "/d", "--bogus", "1"},
                                                        {"--data", "/d", "stray"}}) {
    error.clear();
    EXPECT_FALSE(parse_args(bad, error));
    EXPECT_FALSE(error.empty());
  }
  auto help = parse_args({"--help"}, error);
  ASSERT_TRUE(help);
  EXPECT_TRUE(help->help);
}

}  // namespace
