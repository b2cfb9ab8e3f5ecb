#pragma once
// XXH64 (seed 0 by default): content hashes for ETags and the index checksum.
#include <cstdint>
#include <span>

namespace cfdtiles {
uint64_t xxh64(std::span<const uint8_t> data, uint64_t seed = 0);
}
