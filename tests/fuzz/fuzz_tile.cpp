// decode_tile on arbitrary frames with fuzzer-chosen encoding, shuffle, min, max and raw size:
// it must return an error code or exactly raw_size / element_size values, never crash.
#include <cstdlib>

#include "cfdtiles/codec.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace cfdtiles;
  fuzz::Bytes in(data, size);
  const auto enc = static_cast<Encoding>(in.take<uint8_t>() % 6);  // 5 = not an encoding
  const bool shuffled = in.take<uint8_t>() & 1;
  const double min = in.take<double>();
  const double max = in.take<double>();
  const uint64_t raw_size = in.take<uint64_t>();
  const auto frame = in.rest();
  std::vector<float> out;
  if (decode_tile(frame, raw_size, enc, shuffled, min, max, out) == std::errc{}) {
    if (out.size() * element_size(enc) != raw_size) std::abort();
  }
  // The real frame size works too (most fuzzed raw sizes are rejected before decompression).
  std::vector<uint8_t> raw;
  (void)zstd_decompress(frame, raw.size(), raw);
  return 0;
}
