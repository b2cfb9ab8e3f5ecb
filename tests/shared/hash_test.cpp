// XXH64 against the reference vectors of xxHash's own sanity check (cli/xsum_sanity_check.c).
#include "cfdtiles/hash.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string_view>
#include <vector>

namespace {

using cfdtiles::xxh64;

std::span<const uint8_t> bytes(std::string_view s) { return {reinterpret_cast<const uint8_t*>(s.data()), s.size()}; }

// xxHash's sanity buffer: byte i = top byte of PRIME32 * PRIME64^i (mod 2^64).
std::vector<uint8_t> sanity_buffer(size_t n) {
  std::vector<uint8_t> b(n);
  uint64_t gen = 2654435761u;
  for (size_t i = 0; i < n; ++i) {
    b[i] = static_cast<uint8_t>(gen >> 56);
    gen *= 11400714785074694797ull;
  }
  return b;
}

TEST(Xxh64, StringVectors) {
  EXPECT_EQ(xxh64(bytes("")), 0xEF46DB3751D8E999ull);
  EXPECT_EQ(xxh64(bytes("a")), 0xD24EC4F1A98C6E5Bull);
  EXPECT_EQ(xxh64(bytes("abc")), 0x44BC2CF5AD770999ull);
}

TEST(Xxh64, SanityBufferVectorsCoverEveryLengthBranch) {
  const auto buf = sanity_buffer(222);
  const std::span<const uint8_t> s(buf);
  constexpr uint64_t kPrime = 2654435761u;
  EXPECT_EQ(xxh64(s.first(0), kPrime), 0xAC75FDA2929B17EFull);
  EXPECT_EQ(xxh64(s.first(1), 0), 0xE934A84ADB052768ull);
  EXPECT_EQ(xxh64(s.first(1), kPrime), 0x5014607643A9B4C3ull);
  EXPECT_EQ(xxh64(s.first(4), 0), 0x9136A0DCA57457EEull);
  EXPECT_EQ(xxh64(s.first(14), 0), 0x8282DCC4994E35C8ull);
  EXPECT_EQ(xxh64(s.first(14), kPrime), 0xC3BD6BF63DEB6DF0ull);
  EXPECT_EQ(xxh64(s.first(222), 0), 0xB641AE8CB691C174ull);
  EXPECT_EQ(xxh64(s.first(222), kPrime), 0x20CB8AB7AE10C14Aull);
}

TEST(Xxh64, EveryByteMatters) {
  auto buf = sanity_buffer(100);
  const uint64_t h = xxh64(buf);
  for (size_t i = 0; i < buf.size(); ++i) {
    buf[i] ^= 1;
    EXPECT_NE(xxh64(buf), h) << "flipping byte " << i;
    buf[i] ^= 1;
  }
}

// Fed in pieces of every split (and in bytes one at a time), the streaming form gives the
// one-shot hash: the stripe buffer is carried across update() calls of any size.
TEST(Xxh64, StreamingEqualsOneShotForEverySplit) {
  const auto buf = sanity_buffer(222);
  const std::span<const uint8_t> s(buf);
  for (size_t n : {size_t{0}, size_t{3}, size_t{31}, size_t{32}, size_t{33}, size_t{64}, size_t{101}, size_t{222}})
    for (size_t cut = 0; cut <= n; ++cut) {
      cfdtiles::Xxh64 h(7);
      h.update(s.first(cut));
      h.update(s.subspan(cut, n - cut));
      ASSERT_EQ(h.digest(), xxh64(s.first(n), 7)) << n << " split at " << cut;
    }
  cfdtiles::Xxh64 bytewise;
  for (size_t i = 0; i < buf.size(); ++i) bytewise.update(s.subspan(i, 1));
  EXPECT_EQ(bytewise.digest(), xxh64(s));
  // 64-byte records (the index entries) in runs of 1, 3 and 16.
  const auto big = sanity_buffer(64 * 100);
  cfdtiles::Xxh64 runs;
  for (size_t at = 0, k = 0; at < big.size(); ++k) {
    const size_t len = std::min(big.size() - at, 64 * size_t{k % 3 == 0 ? 1u : k % 3 == 1 ? 3u : 16u});
    runs.update(std::span<const uint8_t>(big).subspan(at, len));
    at += len;
  }
  EXPECT_EQ(runs.digest(), xxh64(big));
}

}  // namespace
