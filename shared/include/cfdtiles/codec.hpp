#pragma once
// Tile codecs: value encodings (f32, f16, q16, q8, u8), byte shuffle, zstd frames.
// Encoders run on trusted data and throw std::invalid_argument on impossible input
// (e.g. f16 of 1e30). Decoders take untrusted bytes and return a DecodeResult (an std::errc
// and the check that failed), never throw (fast_float style).
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace cfdtiles {

enum class Encoding : uint8_t { f32 = 0, f16 = 1, q16 = 2, q8 = 3, u8 = 4 };

std::string_view encoding_name(Encoding e);           // "f32", ...
std::optional<Encoding> parse_encoding(std::string_view name);
size_t element_size(Encoding e);                       // stored bytes per value
std::string_view dtype_name(Encoding e);               // "float32", "float16", "uint16", "uint8"

struct EncodedTile {
  std::vector<uint8_t> bytes;  // the zstd frame as stored in the pack
  uint64_t raw_size = 0;       // decompressed size
  double min = 0, max = 0;     // over all values (dequantisation range)
  bool shuffled = false;
  bool predicted = false;  // the frame holds a predicted stream (tile_predict.hpp), not every element
};

// A tile's stored elements before compression (little-endian, one per value), with the
// min/max over its values (the dequantisation range of q16/q8).
struct ElementTile {
  std::vector<uint8_t> bytes;
  double min = 0, max = 0;
};

// values: float values (all components); encodes, optionally shuffles, compresses.
EncodedTile encode_tile(std::span<const float> values, Encoding e, bool shuffle, int zstd_level);
// The two halves of encode_tile: values -> stored elements; bytes -> (shuffled) zstd frame.
ElementTile encode_elements(std::span<const float> values, Encoding e);
EncodedTile compress_elements(std::vector<uint8_t> bytes, size_t elem_size, bool shuffle, int zstd_level, double min,
                              double max);
// Flags tile: raw bytes, encoding u8.
EncodedTile encode_bytes(std::span<const uint8_t> bytes, bool shuffle, int zstd_level);

// Decoding of untrusted input --------------------------------------------------------------
// What a decoder found: ec == std::errc{} on success, else the error and `check`, a static
// text naming the check that failed ("frame has no content size"). Converts to std::errc.
struct DecodeResult {
  std::errc ec{};
  const char* check = "";
  constexpr DecodeResult() = default;
  constexpr DecodeResult(std::errc e, const char* why) : ec(e), check(why) {}
  constexpr operator std::errc() const { return ec; }  // NOLINT: the std::errc of older callers
  constexpr bool ok() const { return ec == std::errc{}; }
};
// Decompress one zstd frame; fails (std::errc::invalid_argument / value_too_large) if the
// frame is damaged, has no content size, or the size differs from expected_raw_size.
DecodeResult zstd_decompress(std::span<const uint8_t> frame, uint64_t expected_raw_size, std::vector<uint8_t>& out);
// Undo the byte shuffle in place.
DecodeResult unshuffle(std::vector<uint8_t>& bytes, size_t elem_size);
void shuffle_bytes(std::span<const uint8_t> in, size_t elem_size, std::vector<uint8_t>& out);
// Frame -> the bytes it holds (unshuffled): a tile's elements, or a predicted stream.
DecodeResult decompress_elements(std::span<const uint8_t> frame, uint64_t raw_size, size_t elem_size, bool shuffled,
                                 std::vector<uint8_t>& out);
// Stored elements -> float values (dequantised). For u8 each byte becomes a float.
DecodeResult dequantise(std::span<const uint8_t> elements, Encoding e, double min, double max,
                        std::vector<float>& out);
// Full decode of a tile that is not predicted: frame → float values (dequantised). For u8 each byte becomes a float.
DecodeResult decode_tile(std::span<const uint8_t> frame, uint64_t raw_size, Encoding e, bool shuffled, double min,
                         double max, std::vector<float>& out);

// IEEE half conversions (round to nearest even).
uint16_t float_to_half(float f);
float half_to_float(uint16_t h);

}  // namespace cfdtiles
