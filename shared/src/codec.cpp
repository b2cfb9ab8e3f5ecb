// Tile codecs (docs/dataset-format.md "Encodings"): value encoding → optional byte shuffle →
// one zstd frame with its content size in the header. The encoders see trusted builder
// output and throw on impossible input; the decoders see bytes from disk or the network and
// report problems as a DecodeResult naming the check, without throwing or reading out of bounds.
#include "cfdtiles/codec.hpp"

#include <zstd.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <iterator>
#include <memory>
#include <new>
#include <sstream>
#include <stdexcept>

#include "cfdtiles/grid.hpp"

namespace cfdtiles {
namespace {

static_assert(std::endian::native == std::endian::little, "tiles are little-endian; this code memcpy's values");

constexpr double kQ16 = 65535.0;
constexpr double kQ8 = 255.0;
constexpr float kHalfMax = 65504.0f;

// The largest tile the format allows (kMaxLod with halo, a 3-vector of float32). A decoder
// refuses to allocate more than this whatever an untrusted index entry claims.
constexpr uint64_t kMaxRawTileBytes = static_cast<uint64_t>(tile_voxels(kMaxLod, 1)) * 3 * 4;

struct CCtxDeleter {
  void operator()(ZSTD_CCtx* c) const { ZSTD_freeCCtx(c); }
};
struct DCtxDeleter {
  void operator()(ZSTD_DCtx* d) const { ZSTD_freeDCtx(d); }
};

// One context per thread: creating a context per tile costs more than compressing a small tile.
ZSTD_CCtx* thread_cctx() {
  thread_local std::unique_ptr<ZSTD_CCtx, CCtxDeleter> ctx{ZSTD_createCCtx()};
  if (!ctx) throw std::bad_alloc();
  return ctx.get();
}
ZSTD_DCtx* thread_dctx() {
  thread_local std::unique_ptr<ZSTD_DCtx, DCtxDeleter> ctx{ZSTD_createDCtx()};
  return ctx.get();
}

std::vector<uint8_t> zstd_compress(std::span<const uint8_t> raw, int level) {
  if (level < ZSTD_minCLevel() || level > ZSTD_maxCLevel()) {
    std::ostringstream s;
    s << "zstd level " << level << " is outside [" << ZSTD_minCLevel() << ", " << ZSTD_maxCLevel() << "]";
    throw std::invalid_argument(s.str());
  }
  ZSTD_CCtx* c = thread_cctx();
  ZSTD_CCtx_reset(c, ZSTD_reset_session_and_parameters);
  ZSTD_CCtx_setParameter(c, ZSTD_c_compressionLevel, level);
  ZSTD_CCtx_setParameter(c, ZSTD_c_contentSizeFlag, 1);  // the format requires it
  ZSTD_CCtx_setParameter(c, ZSTD_c_checksumFlag, 0);     // the index carries XXH64 of the frame
  std::vector<uint8_t> out(ZSTD_compressBound(raw.size()));
  const size_t n = ZSTD_compress2(c, out.data(), out.size(), raw.data(), raw.size());
  if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
  out.resize(n);
  return out;
}

void check_finite(std::span<const float> values, Encoding e) {
  for (size_t i = 0; i < values.size(); ++i)
    if (!std::isfinite(values[i])) {
      std::ostringstream s;
      s << "cannot encode non-finite value " << values[i] << " (index " << i << ") as " << encoding_name(e)
        << ": the builder must replace invalid values first";
      throw std::invalid_argument(s.str());
    }
}

template <typename T>
void append_as(std::vector<uint8_t>& raw, size_t i, T v) {
  std::memcpy(raw.data() + i * sizeof(T), &v, sizeof(T));
}

template <typename T>
T load_as(const uint8_t* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

std::vector<uint8_t> quantise(std::span<const float> values, double min, double max, double q_max, size_t elem) {
  std::vector<uint8_t> raw(values.size() * elem);
  const double range = max - min;
  const double scale = range > 0 ? q_max / range : 0.0;  // max == min: every q is 0
  for (size_t i = 0; i < values.size(); ++i) {
    const double q = std::clamp(std::round((static_cast<double>(values[i]) - min) * scale), 0.0, q_max);
    if (elem == 2)
      append_as(raw, i, static_cast<uint16_t>(q));
    else
      raw[i] = static_cast<uint8_t>(q);
  }
  return raw;
}

}  // namespace

EncodedTile compress_elements(std::vector<uint8_t> raw, size_t elem, bool shuffle, int zstd_level, double min,
                              double max) {
  EncodedTile t;
  t.raw_size = raw.size();
  t.min = min;
  t.max = max;
  t.shuffled = shuffle;
  if (shuffle && elem > 1) {
    std::vector<uint8_t> planes;
    shuffle_bytes(raw, elem, planes);
    raw.swap(planes);
  }
  t.bytes = zstd_compress(raw, zstd_level);
  return t;
}

namespace {
// The one table of encodings (docs/dataset-format.md "Encodings"): id = position.
struct EncodingInfo {
  Encoding id;
  std::string_view name;
  size_t element_size;
  std::string_view dtype;  // of the stored element, as X-Tile-Dtype says it
};
constexpr EncodingInfo kEncodings[] = {
    {Encoding::f32, "f32", 4, "float32"}, {Encoding::f16, "f16", 2, "float16"}, {Encoding::q16, "q16", 2, "uint16"},
    {Encoding::q8, "q8", 1, "uint8"},     {Encoding::u8, "u8", 1, "uint8"},
};
static_assert(std::size(kEncodings) == static_cast<size_t>(Encoding::u8) + 1);

const EncodingInfo* info(Encoding e) {
  const auto i = static_cast<size_t>(e);
  return i < std::size(kEncodings) && kEncodings[i].id == e ? &kEncodings[i] : nullptr;
}
}  // namespace

std::string_view encoding_name(Encoding e) {
  const EncodingInfo* i = info(e);
  return i ? i->name : "invalid";
}

std::optional<Encoding> parse_encoding(std::string_view name) {
  for (const EncodingInfo& i : kEncodings)
    if (i.name == name) return i.id;
  return std::nullopt;
}

size_t element_size(Encoding e) {
  const EncodingInfo* i = info(e);
  return i ? i->element_size : 0;
}

std::string_view dtype_name(Encoding e) {
  const EncodingInfo* i = info(e);
  return i ? i->dtype : "invalid";
}

// Round to nearest even (F. Giesen, "float_to_half_fast3_rtne"): normal results round by
// adding 0xfff plus the lowest kept mantissa bit; subnormal results let the FPU round by
// adding a magic float that aligns the 10 kept bits at the bottom of the mantissa.
uint16_t float_to_half(float f) {
  uint32_t x = std::bit_cast<uint32_t>(f);
  const uint32_t sign = x & 0x80000000u;
  x ^= sign;
  uint16_t h;
  if (x >= 0x47800000u) {  // >= 65536, inf or NaN
    h = x > 0x7f800000u ? 0x7e00 : 0x7c00;
  } else if (x < 0x38800000u) {  // below the smallest normal half 2^-14
    constexpr uint32_t kDenormMagic = ((127 - 15) + (23 - 10) + 1) << 23;
    const float r = std::bit_cast<float>(x) + std::bit_cast<float>(kDenormMagic);
    h = static_cast<uint16_t>(std::bit_cast<uint32_t>(r) - kDenormMagic);
  } else {
    const uint32_t mant_odd = (x >> 13) & 1u;
    x += (static_cast<uint32_t>(15 - 127) << 23) + 0xfffu;
    x += mant_odd;
    h = static_cast<uint16_t>(x >> 13);
  }
  return static_cast<uint16_t>(h | (sign >> 16));
}

float half_to_float(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
  const uint32_t exp = (h >> 10) & 0x1fu;
  const uint32_t mant = h & 0x3ffu;
  if (exp == 0) {  // zero or subnormal: mant * 2^-24, exact in float
    const float v = static_cast<float>(mant) * 5.9604644775390625e-8f;
    return sign ? -v : v;
  }
  if (exp == 31) return std::bit_cast<float>(sign | 0x7f800000u | (mant << 13));
  return std::bit_cast<float>(sign | ((exp + 112u) << 23) | (mant << 13));
}

void shuffle_bytes(std::span<const uint8_t> in, size_t elem_size, std::vector<uint8_t>& out) {
  if (elem_size == 0 || in.size() % elem_size != 0)
    throw std::invalid_argument("shuffle: " + std::to_string(in.size()) + " bytes is not a whole number of " +
                                std::to_string(elem_size) + "-byte elements");
  const size_t n = in.size() / elem_size;
  out.resize(in.size());
  for (size_t b = 0; b < elem_size; ++b) {
    uint8_t* plane = out.data() + b * n;
    for (size_t i = 0; i < n; ++i) plane[i] = in[i * elem_size + b];
  }
}

DecodeResult unshuffle(std::vector<uint8_t>& bytes, size_t elem_size) {
  if (elem_size == 0 || bytes.size() % elem_size != 0)
    return {std::errc::invalid_argument, "shuffled bytes are not a whole number of elements"};
  if (elem_size == 1) return {};
  const size_t n = bytes.size() / elem_size;
  std::vector<uint8_t> out;
  try {
    out.resize(bytes.size());
  } catch (const std::bad_alloc&) {
    return {std::errc::not_enough_memory, "no memory to unshuffle"};
  }
  for (size_t b = 0; b < elem_size; ++b) {
    const uint8_t* plane = bytes.data() + b * n;
    for (size_t i = 0; i < n; ++i) out[i * elem_size + b] = plane[i];
  }
  bytes.swap(out);
  return {};
}

ElementTile encode_elements(std::span<const float> values, Encoding e) {
  if (element_size(e) == 0) throw std::invalid_argument("unknown encoding id " + std::to_string(int(e)));
  check_finite(values, e);
  double min = 0, max = 0;
  if (!values.empty()) {
    const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
    min = *lo;
    max = *hi;
  }
  std::vector<uint8_t> raw;
  switch (e) {
    case Encoding::f32:
      raw.resize(values.size() * 4);
      if (!values.empty()) std::memcpy(raw.data(), values.data(), raw.size());
      break;
    case Encoding::f16:
      raw.resize(values.size() * 2);
      for (size_t i = 0; i < values.size(); ++i) {
        if (std::fabs(values[i]) > kHalfMax) {
          std::ostringstream s;
          s << "f16 cannot hold value " << values[i] << " (index " << i
            << "): its range is +-65504; use f32 or q16 for this quantity";
          throw std::invalid_argument(s.str());
        }
        append_as(raw, i, float_to_half(values[i]));
      }
      break;
    case Encoding::q16:
      raw = quantise(values, min, max, kQ16, 2);
      break;
    case Encoding::q8:
      raw = quantise(values, min, max, kQ8, 1);
      break;
    case Encoding::u8:
      raw.resize(values.size());
      for (size_t i = 0; i < values.size(); ++i) {
        if (values[i] < 0 || values[i] > 255 || values[i] != std::floor(values[i])) {
          std::ostringstream s;
          s << "u8 holds whole numbers 0..255, got " << values[i] << " (index " << i << ")";
          throw std::invalid_argument(s.str());
        }
        raw[i] = static_cast<uint8_t>(values[i]);
      }
      break;
  }
  return ElementTile{std::move(raw), min, max};
}

EncodedTile encode_tile(std::span<const float> values, Encoding e, bool shuffle, int zstd_level) {
  ElementTile t = encode_elements(values, e);
  return compress_elements(std::move(t.bytes), element_size(e), shuffle, zstd_level, t.min, t.max);
}

EncodedTile encode_bytes(std::span<const uint8_t> bytes, bool shuffle, int zstd_level) {
  double min = 0, max = 0;
  if (!bytes.empty()) {
    const auto [lo, hi] = std::minmax_element(bytes.begin(), bytes.end());
    min = *lo;
    max = *hi;
  }
  return compress_elements(std::vector<uint8_t>(bytes.begin(), bytes.end()), 1, shuffle, zstd_level, min, max);
}

DecodeResult zstd_decompress(std::span<const uint8_t> frame, uint64_t expected_raw_size, std::vector<uint8_t>& out) {
  // Exactly one frame, nothing after it: the index's stored size must cover the frame.
  const size_t frame_size = ZSTD_findFrameCompressedSize(frame.data(), frame.size());
  if (ZSTD_isError(frame_size)) return {std::errc::invalid_argument, "not a complete zstd frame"};
  if (frame_size != frame.size()) return {std::errc::invalid_argument, "bytes after the zstd frame"};
  const unsigned long long content = ZSTD_getFrameContentSize(frame.data(), frame.size());
  if (content == ZSTD_CONTENTSIZE_UNKNOWN || content == ZSTD_CONTENTSIZE_ERROR)
    return {std::errc::invalid_argument, "zstd frame has no content size"};
  if (content != expected_raw_size)
    return {std::errc::invalid_argument, "zstd content size differs from the index's raw size"};
  if (expected_raw_size > kMaxRawTileBytes) return {std::errc::value_too_large, "raw size past the largest tile"};
  ZSTD_DCtx* d = thread_dctx();
  if (!d) return {std::errc::not_enough_memory, "no zstd decompression context"};
  try {
    out.resize(expected_raw_size);
  } catch (const std::bad_alloc&) {
    return {std::errc::not_enough_memory, "no memory for the raw tile"};
  }
  ZSTD_DCtx_reset(d, ZSTD_reset_session_only);
  const size_t n = ZSTD_decompressDCtx(d, out.data(), out.size(), frame.data(), frame.size());
  if (ZSTD_isError(n) || n != expected_raw_size) {
    out.clear();
    return {std::errc::invalid_argument, "zstd frame does not decompress"};
  }
  return {};
}

DecodeResult decompress_elements(std::span<const uint8_t> frame, uint64_t raw_size, size_t elem, bool shuffled,
                                 std::vector<uint8_t>& out) {
  if (elem == 0) return {std::errc::invalid_argument, "unknown encoding"};
  if (raw_size % elem != 0) return {std::errc::invalid_argument, "raw size is not a whole number of elements"};
  if (DecodeResult r = zstd_decompress(frame, raw_size, out); !r.ok()) return r;
  if (shuffled)
    if (DecodeResult r = unshuffle(out, elem); !r.ok()) return r;
  return {};
}

DecodeResult dequantise(std::span<const uint8_t> raw, Encoding e, double min, double max, std::vector<float>& out) {
  const size_t elem = element_size(e);
  if (elem == 0) return {std::errc::invalid_argument, "unknown encoding"};
  if (raw.size() % elem != 0) return {std::errc::invalid_argument, "elements are not a whole number"};
  const bool quantised = e == Encoding::q16 || e == Encoding::q8;
  if (quantised && !(std::isfinite(min) && std::isfinite(max) && min <= max))
    return {std::errc::invalid_argument, "quantised tile without a finite min <= max"};
  const size_t n = raw.size() / elem;
  try {
    out.resize(n);
  } catch (const std::bad_alloc&) {
    return {std::errc::not_enough_memory, "no memory for the values"};
  }
  const uint8_t* p = raw.data();
  switch (e) {
    case Encoding::f32:
      if (n) std::memcpy(out.data(), p, n * 4);
      break;
    case Encoding::f16:
      for (size_t i = 0; i < n; ++i) out[i] = half_to_float(load_as<uint16_t>(p + 2 * i));
      break;
    case Encoding::q16: {
      const double step = (max - min) / kQ16;
      for (size_t i = 0; i < n; ++i) out[i] = static_cast<float>(min + load_as<uint16_t>(p + 2 * i) * step);
      break;
    }
    case Encoding::q8: {
      const double step = (max - min) / kQ8;
      for (size_t i = 0; i < n; ++i) out[i] = static_cast<float>(min + p[i] * step);
      break;
    }
    case Encoding::u8:
      for (size_t i = 0; i < n; ++i) out[i] = p[i];
      break;
  }
  return {};
}

DecodeResult decode_tile(std::span<const uint8_t> frame, uint64_t raw_size, Encoding e, bool shuffled, double min,
                         double max, std::vector<float>& out) {
  const bool quantised = e == Encoding::q16 || e == Encoding::q8;
  if (quantised && !(std::isfinite(min) && std::isfinite(max) && min <= max))
    return {std::errc::invalid_argument, "quantised tile without a finite min <= max"};
  std::vector<uint8_t> raw;
  if (DecodeResult r = decompress_elements(frame, raw_size, element_size(e), shuffled, raw); !r.ok()) return r;
  return dequantise(raw, e, min, max, out);
}

}  // namespace cfdtiles
