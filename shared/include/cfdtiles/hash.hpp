#pragma once
// XXH64 (seed 0 by default): content hashes for ETags and the index checksum.
#include <cstddef>
#include <cstdint>
#include <span>

namespace cfdtiles {

uint64_t xxh64(std::span<const uint8_t> data, uint64_t seed = 0);

// The same hash fed in pieces (the builder hashes index entries as it writes them, without
// holding them all): update() any number of times, then digest(), which equals xxh64() of
// all the bytes given, in order.
class Xxh64 {
 public:
  explicit Xxh64(uint64_t seed = 0);
  void update(std::span<const uint8_t> data);
  uint64_t digest() const;

 private:
  uint64_t seed_;
  uint64_t acc_[4];
  uint64_t total_ = 0;
  uint8_t stripe_[32] = {};  // bytes of an incomplete 32-byte stripe
  size_t buffered_ = 0;
};

}  // namespace cfdtiles
