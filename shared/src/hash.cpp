// XXH64 (Yann Collet's xxHash, 64-bit variant), written from the published algorithm
// specification (xxhash.com, doc/xxhash_spec.md). Debian's zstd does not export its
// internal copy, and one function is not worth a new dependency. Checked against the
// reference test vectors in tests/shared/hash_test.cpp.
#include "cfdtiles/hash.hpp"

#include <algorithm>
#include <bit>
#include <cstring>

namespace cfdtiles {
namespace {

constexpr uint64_t kP1 = 0x9E3779B185EBCA87ull;
constexpr uint64_t kP2 = 0xC2B2AE3D27D4EB4Full;
constexpr uint64_t kP3 = 0x165667B19E3779F9ull;
constexpr uint64_t kP4 = 0x85EBCA77C2B2AE63ull;
constexpr uint64_t kP5 = 0x27D4EB2F165667C5ull;

static_assert(std::endian::native == std::endian::little, "xxh64 reads lanes as little-endian words");

uint64_t read64(const uint8_t* p) {
  uint64_t v;
  std::memcpy(&v, p, 8);
  return v;
}
uint32_t read32(const uint8_t* p) {
  uint32_t v;
  std::memcpy(&v, p, 4);
  return v;
}

uint64_t round64(uint64_t acc, uint64_t lane) {
  acc += lane * kP2;
  acc = std::rotl(acc, 31);
  return acc * kP1;
}

uint64_t merge(uint64_t acc, uint64_t v) {
  acc ^= round64(0, v);
  return acc * kP1 + kP4;
}

}  // namespace

Xxh64::Xxh64(uint64_t seed) : seed_(seed), acc_{seed + kP1 + kP2, seed + kP2, seed, seed - kP1} {}

void Xxh64::update(std::span<const uint8_t> data) {
  // An empty span may carry a null pointer, which memcpy must never see.
  if (data.empty()) return;
  const uint8_t* p = data.data();
  const uint8_t* const end = p + data.size();
  total_ += data.size();
  auto consume = [this](const uint8_t* stripe) {
    for (int lane = 0; lane < 4; ++lane) acc_[lane] = round64(acc_[lane], read64(stripe + 8 * lane));
  };
  if (buffered_ > 0) {
    const size_t take = std::min<size_t>(32 - buffered_, data.size());
    std::memcpy(stripe_ + buffered_, p, take);
    buffered_ += take;
    p += take;
    if (buffered_ < 32) return;
    consume(stripe_);
    buffered_ = 0;
  }
  for (; end - p >= 32; p += 32) consume(p);
  std::memcpy(stripe_, p, static_cast<size_t>(end - p));
  buffered_ = static_cast<size_t>(end - p);
}

uint64_t Xxh64::digest() const {
  uint64_t h;
  if (total_ >= 32) {
    h = std::rotl(acc_[0], 1) + std::rotl(acc_[1], 7) + std::rotl(acc_[2], 12) + std::rotl(acc_[3], 18);
    for (uint64_t v : acc_) h = merge(h, v);
  } else {
    h = seed_ + kP5;
  }
  h += total_;
  const uint8_t* p = stripe_;
  const uint8_t* const end = stripe_ + buffered_;
  for (; p + 8 <= end; p += 8) h = std::rotl(h ^ round64(0, read64(p)), 27) * kP1 + kP4;
  if (p + 4 <= end) {
    h = std::rotl(h ^ (uint64_t{read32(p)} * kP1), 23) * kP2 + kP3;
    p += 4;
  }
  for (; p < end; ++p) h = std::rotl(h ^ (uint64_t{*p} * kP5), 11) * kP1;
  h ^= h >> 33;
  h *= kP2;
  h ^= h >> 29;
  h *= kP3;
  h ^= h >> 32;
  return h;
}

uint64_t xxh64(std::span<const uint8_t> data, uint64_t seed) {
  Xxh64 h(seed);
  h.update(data);
  return h.digest();
}

}  // namespace cfdtiles
