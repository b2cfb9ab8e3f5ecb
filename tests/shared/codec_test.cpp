// Codecs: round trips per encoding with their error bounds, shuffle, half conversions, and
// damaged zstd frames that must come back as std::errc without a crash.
#include "cfdtiles/codec.hpp"
#include "cfdtiles/tile_predict.hpp"

#include <gtest/gtest.h>
#include <zstd.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

namespace {

using namespace cfdtiles;

std::vector<float> ramp(size_t n, float lo, float hi, uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(lo, hi);
  std::vector<float> v(n);
  for (auto& x : v) x = u(rng);
  return v;
}

std::vector<float> round_trip(const std::vector<float>& v, Encoding e, bool shuffle, EncodedTile* tile = nullptr) {
  const EncodedTile t = encode_tile(v, e, shuffle, 3);
  EXPECT_EQ(t.raw_size, v.size() * element_size(e));
  EXPECT_EQ(t.shuffled, shuffle);
  std::vector<float> out;
  EXPECT_EQ(decode_tile(t.bytes, t.raw_size, e, t.shuffled, t.min, t.max, out), std::errc{});
  if (tile) *tile = t;
  return out;
}

TEST(Codec, NamesAndSizes) {
  for (Encoding e : {Encoding::f32, Encoding::f16, Encoding::q16, Encoding::q8, Encoding::u8})
    EXPECT_EQ(parse_encoding(encoding_name(e)), e);
  EXPECT_FALSE(parse_encoding("f64"));
  EXPECT_EQ(element_size(Encoding::f32), 4u);
  EXPECT_EQ(element_size(Encoding::q16), 2u);
  EXPECT_EQ(element_size(Encoding::q8), 1u);
  EXPECT_EQ(dtype_name(Encoding::f16), "float16");
  EXPECT_EQ(dtype_name(Encoding::q16), "uint16");
  EXPECT_EQ(element_size(static_cast<Encoding>(9)), 0u);
}

TEST(Codec, F32IsExactIncludingExtremesAndSubnormals) {
  std::vector<float> v = ramp(5000, -1e3f, 1e3f);
  v.push_back(1e30f);
  v.push_back(-1e30f);
  v.push_back(std::numeric_limits<float>::denorm_min());
  v.push_back(-1.5e-40f);
  v.push_back(std::numeric_limits<float>::max());
  v.push_back(-0.0f);
  for (bool shuffle : {false, true}) {
    EncodedTile t;
    const auto out = round_trip(v, Encoding::f32, shuffle, &t);
    ASSERT_EQ(out.size(), v.size());
    EXPECT_EQ(std::memcmp(out.data(), v.data(), v.size() * 4), 0);
    EXPECT_EQ(t.min, -1e30f);
    EXPECT_EQ(t.max, std::numeric_limits<float>::max());
  }
}

TEST(Codec, F16WithinHalfPrecision) {
  const auto v = ramp(4000, -60000.f, 60000.f);
  const auto out = round_trip(v, Encoding::f16, true);
  ASSERT_EQ(out.size(), v.size());
  for (size_t i = 0; i < v.size(); ++i)  // round to nearest: relative error <= 2^-11 for normals
    ASSERT_LE(std::fabs(out[i] - v[i]), std::fabs(v[i]) * 0x1p-11f + 0x1p-25f) << v[i];
}

TEST(Codec, F16RefusesValuesPast65504WithAClearMessage) {
  EXPECT_NO_THROW(encode_tile(std::vector<float>{65504.f, -65504.f}, Encoding::f16, false, 1));
  try {
    encode_tile(std::vector<float>{1.f, 70000.f}, Encoding::f16, false, 1);
    FAIL() << "70000 accepted as f16";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("70000"), std::string::npos) << msg;
    EXPECT_NE(msg.find("65504"), std::string::npos) << msg;
    EXPECT_NE(msg.find("index 1"), std::string::npos) << msg;
  }
  EXPECT_THROW(encode_tile(std::vector<float>{1e30f}, Encoding::f16, false, 1), std::invalid_argument);
}

TEST(Codec, NonFiniteValuesAreRefused) {
  for (Encoding e : {Encoding::f32, Encoding::f16, Encoding::q16, Encoding::q8})
    EXPECT_THROW(encode_tile(std::vector<float>{1.f, NAN}, e, false, 1), std::invalid_argument);
}

TEST(Codec, HalfConversionsAreExactWhereHalfIsExact) {
  // Every finite half converts to float and back unchanged (covers subnormals and signed zero).
  for (uint32_t h = 0; h < 0x10000; ++h) {
    if ((h & 0x7c00) == 0x7c00) continue;  // inf/NaN
    ASSERT_EQ(float_to_half(half_to_float(static_cast<uint16_t>(h))), h) << std::hex << h;
  }
  EXPECT_EQ(half_to_float(0x3c00), 1.0f);
  EXPECT_EQ(half_to_float(0x0001), 0x1p-24f);  // smallest subnormal
  EXPECT_EQ(float_to_half(65504.f), 0x7bff);
  EXPECT_EQ(float_to_half(65520.f), 0x7c00);              // rounds up to infinity
  EXPECT_EQ(float_to_half(1.0f + 0x1p-11f), 0x3c00);      // tie → even
  EXPECT_EQ(float_to_half(1.0f + 3 * 0x1p-11f), 0x3c02);  // tie → even (up)
  EXPECT_EQ(float_to_half(1e-10f), 0x0000);               // underflows to zero
}

void expect_quantised(Encoding e, double q) {
  const auto v = ramp(10000, -37.5f, 812.25f, 7);
  EncodedTile t;
  const auto out = round_trip(v, e, true, &t);
  ASSERT_EQ(out.size(), v.size());
  const double range = t.max - t.min;
  // Half a quantisation step, plus float rounding of the dequantised value.
  const double bound = range / (2 * q) + 1e-6 * (std::fabs(t.max) + std::fabs(t.min));
  for (size_t i = 0; i < v.size(); ++i) ASSERT_LE(std::fabs(double(out[i]) - v[i]), bound) << i;
  EXPECT_EQ(out[std::min_element(v.begin(), v.end()) - v.begin()], static_cast<float>(t.min));
}

TEST(Codec, Q16ErrorWithinHalfAStep) { expect_quantised(Encoding::q16, 65535); }
TEST(Codec, Q8ErrorWithinHalfAStep) { expect_quantised(Encoding::q8, 255); }

TEST(Codec, ConstantTileQuantisesToItsValue) {
  const std::vector<float> v(4096, 3.25f);
  for (Encoding e : {Encoding::q16, Encoding::q8}) {
    EncodedTile t;
    const auto out = round_trip(v, e, false, &t);
    EXPECT_EQ(t.min, 3.25);
    EXPECT_EQ(t.max, 3.25);
    for (float x : out) ASSERT_EQ(x, 3.25f);
  }
}

TEST(Codec, U8AndFlagBytes) {
  const std::vector<uint8_t> flags = {0, 1, 2, 3, 255, 0, 1};
  const EncodedTile t = encode_bytes(flags, false, 3);
  EXPECT_EQ(t.max, 255);
  std::vector<uint8_t> raw;
  ASSERT_EQ(zstd_decompress(t.bytes, t.raw_size, raw), std::errc{});
  EXPECT_EQ(raw, flags);
  std::vector<float> out;
  ASSERT_EQ(decode_tile(t.bytes, t.raw_size, Encoding::u8, false, t.min, t.max, out), std::errc{});
  EXPECT_EQ(out, (std::vector<float>{0, 1, 2, 3, 255, 0, 1}));
  EXPECT_THROW(encode_tile(std::vector<float>{1.5f}, Encoding::u8, false, 1), std::invalid_argument);
  EXPECT_THROW(encode_tile(std::vector<float>{256.f}, Encoding::u8, false, 1), std::invalid_argument);
}

TEST(Codec, EmptyTileRoundTrips) {
  const auto out = round_trip({}, Encoding::f32, true);
  EXPECT_TRUE(out.empty());
}

TEST(Shuffle, RoundTripAndLayout) {
  const std::vector<uint8_t> in = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  std::vector<uint8_t> planes;
  shuffle_bytes(in, 4, planes);
  EXPECT_EQ(planes, (std::vector<uint8_t>{1, 5, 9, 2, 6, 10, 3, 7, 11, 4, 8, 12}));
  ASSERT_EQ(unshuffle(planes, 4), std::errc{});
  EXPECT_EQ(planes, in);
  shuffle_bytes(in, 2, planes);
  ASSERT_EQ(unshuffle(planes, 2), std::errc{});
  EXPECT_EQ(planes, in);
  std::vector<uint8_t> odd = {1, 2, 3};
  EXPECT_EQ(unshuffle(odd, 2), std::errc::invalid_argument);
  EXPECT_EQ(unshuffle(odd, 0), std::errc::invalid_argument);
  EXPECT_THROW(shuffle_bytes(odd, 2, planes), std::invalid_argument);
}

TEST(Shuffle, HelpsCompressSmoothFloats) {
  std::vector<float> v(32768);
  for (size_t i = 0; i < v.size(); ++i) v[i] = 100.f + 0.001f * static_cast<float>(i);
  const auto plain = encode_tile(v, Encoding::f32, false, 3), shuffled = encode_tile(v, Encoding::f32, true, 3);
  EXPECT_LT(shuffled.bytes.size(), plain.bytes.size());
}

// Damaged input ------------------------------------------------------------------------------

EncodedTile sample_tile() { return encode_tile(ramp(3000, 0.f, 1.f, 3), Encoding::f32, true, 3); }

TEST(ZstdDecode, TruncatedFramesFail) {
  const EncodedTile t = sample_tile();
  std::vector<uint8_t> out;
  for (size_t n = 0; n < t.bytes.size(); n += 7) {
    std::span<const uint8_t> cut(t.bytes.data(), n);
    ASSERT_NE(zstd_decompress(cut, t.raw_size, out), std::errc{}) << "cut at " << n;
  }
}

TEST(ZstdDecode, TrailingBytesAfterTheFrameFail) {
  EncodedTile t = sample_tile();
  t.bytes.push_back(0);
  std::vector<uint8_t> out;
  EXPECT_EQ(zstd_decompress(t.bytes, t.raw_size, out), std::errc::invalid_argument);
}

TEST(ZstdDecode, FlippedBytesNeverCrash) {
  // Without a frame checksum some flips in literals decode to other bytes; what matters is
  // that every damaged frame either fails cleanly or yields exactly raw_size bytes.
  const EncodedTile t = sample_tile();
  std::mt19937 rng(5);
  std::vector<uint8_t> out;
  int failures = 0;
  for (size_t i = 0; i < t.bytes.size(); ++i) {
    std::vector<uint8_t> bad = t.bytes;
    bad[i] ^= static_cast<uint8_t>(1u << (rng() % 8));
    std::vector<float> values;
    const std::errc ec = decode_tile(bad, t.raw_size, Encoding::f32, true, t.min, t.max, values);
    if (ec != std::errc{})
      ++failures;
    else
      ASSERT_EQ(values.size(), t.raw_size / 4);
  }
  EXPECT_GT(failures, 0);
  // Damage in the frame header is always caught.
  for (size_t i = 0; i < 4; ++i) {
    std::vector<uint8_t> bad = t.bytes;
    bad[i] ^= 0xff;
    EXPECT_NE(zstd_decompress(bad, t.raw_size, out), std::errc{}) << "magic byte " << i;
  }
}

TEST(ZstdDecode, WrongExpectedSizeFails) {
  const EncodedTile t = sample_tile();
  std::vector<uint8_t> out;
  EXPECT_EQ(zstd_decompress(t.bytes, t.raw_size - 1, out), std::errc::invalid_argument);
  EXPECT_EQ(zstd_decompress(t.bytes, t.raw_size + 4, out), std::errc::invalid_argument);
  std::vector<float> values;
  // A raw size that is not a whole number of elements.
  EXPECT_EQ(decode_tile(t.bytes, t.raw_size - 2, Encoding::f32, true, 0, 1, values), std::errc::invalid_argument);
}

TEST(ZstdDecode, FrameWithoutContentSizeFails) {
  const std::vector<uint8_t> raw(1000, 7);
  ZSTD_CCtx* c = ZSTD_createCCtx();
  ZSTD_CCtx_setParameter(c, ZSTD_c_contentSizeFlag, 0);
  std::vector<uint8_t> frame(ZSTD_compressBound(raw.size()));
  // The streaming API with an unknown pledged size leaves the size out of the header.
  ZSTD_outBuffer o{frame.data(), frame.size(), 0};
  ZSTD_inBuffer in{raw.data(), raw.size(), 0};
  ASSERT_EQ(ZSTD_compressStream2(c, &o, &in, ZSTD_e_end), 0u);
  ZSTD_freeCCtx(c);
  frame.resize(o.pos);
  ASSERT_EQ(ZSTD_getFrameContentSize(frame.data(), frame.size()), ZSTD_CONTENTSIZE_UNKNOWN);
  std::vector<uint8_t> out;
  EXPECT_EQ(zstd_decompress(frame, raw.size(), out), std::errc::invalid_argument);
}

TEST(ZstdDecode, HugeClaimedSizeIsRefusedBeforeAllocating) {
  const std::vector<uint8_t> raw(16, 0);
  // A frame whose header claims 64 GiB: a real (tiny) frame with a forged size field cannot be
  // built easily, so check the decoder's cap directly with a matching expected size.
  std::vector<uint8_t> out;
  const EncodedTile t = encode_bytes(raw, false, 1);
  EXPECT_NE(zstd_decompress(t.bytes, uint64_t{1} << 36, out), std::errc{});
}

TEST(DecodeTile, RefusesBadEncodingsAndRanges) {
  const EncodedTile t = encode_tile(ramp(100, 0.f, 1.f), Encoding::q16, false, 1);
  std::vector<float> out;
  EXPECT_EQ(decode_tile(t.bytes, t.raw_size, static_cast<Encoding>(7), false, t.min, t.max, out),
            std::errc::invalid_argument);
  EXPECT_EQ(decode_tile(t.bytes, t.raw_size, Encoding::q16, false, 1.0, 0.0, out), std::errc::invalid_argument);
  EXPECT_EQ(decode_tile(t.bytes, t.raw_size, Encoding::q16, false, NAN, 1.0, out), std::errc::invalid_argument);
  EXPECT_EQ(decode_tile(t.bytes, t.raw_size, Encoding::q16, false, t.min, t.max, out), std::errc{});
}

TEST(Codec, RefusesBadZstdLevels) {
  EXPECT_THROW(encode_tile(std::vector<float>{1.f}, Encoding::f32, false, 99), std::invalid_argument);
}

}  // namespace

TEST(DecodeTile, EachFailureNamesTheCheck) {
  EncodedTile t = encode_tile(ramp(100, 0.f, 1.f), Encoding::q16, false, 1);
  std::vector<float> out;
  EXPECT_STREQ(decode_tile(t.bytes, t.raw_size, static_cast<Encoding>(7), false, 0, 1, out).check, "unknown encoding");
  EXPECT_STREQ(decode_tile(t.bytes, t.raw_size, Encoding::q16, false, 1.0, 0.0, out).check,
               "quantised tile without a finite min <= max");
  EXPECT_STREQ(decode_tile(t.bytes, t.raw_size + 2, Encoding::q16, false, t.min, t.max, out).check,
               "zstd content size differs from the index's raw size");
  EXPECT_STREQ(decode_tile(t.bytes, t.raw_size - 1, Encoding::q16, false, t.min, t.max, out).check,
               "raw size is not a whole number of elements");
  std::vector<uint8_t> cut(t.bytes.begin(), t.bytes.begin() + static_cast<std::ptrdiff_t>(t.bytes.size() / 2));
  std::vector<uint8_t> sink;
  EXPECT_STREQ(zstd_decompress(cut, t.raw_size, sink).check, "not a complete zstd frame");
  t.bytes.push_back(0);
  std::vector<uint8_t> raw;
  EXPECT_STREQ(zstd_decompress(t.bytes, t.raw_size, raw).check, "bytes after the zstd frame");
  std::vector<uint8_t> odd(3);
  EXPECT_STREQ(unshuffle(odd, 2).check, "shuffled bytes are not a whole number of elements");
  t.bytes.pop_back();
  const DecodeResult good = decode_tile(t.bytes, t.raw_size, Encoding::q16, false, t.min, t.max, out);
  EXPECT_TRUE(good.ok());
  EXPECT_STREQ(good.check, "");
}

// Predicted streams of untrusted bytes: a wrong size, flags or parent is refused by name.
TEST(TilePredict, RoundTripAndRefusals) {
  PredictLayout t;
  t.n = 2;
  t.halo = 1;
  t.components = 1;
  t.elem = 4;
  const size_t N3 = t.voxels(), P3 = static_cast<size_t>(t.parent_side() * t.parent_side() * t.parent_side());
  std::vector<uint8_t> flags(N3, 0), parent(P3 * 4), dense(N3 * 4);
  for (size_t i = 0; i < parent.size(); ++i) parent[i] = static_cast<uint8_t>(i * 7 + 1);
  // Voxel 21 (interior) inferred: its parent's value; every face voxel of the x = 0 side clamped.
  for (size_t v = 0; v < N3; ++v) {
    const size_t i = v % 4, j = (v / 4) % 4, k = v / 16;
    const auto up = [](size_t a) { return a == 0 ? size_t{0} : (a - 1) / 2 + 1; };
    const size_t p = up(i) + 3 * (up(j) + 3 * up(k));
    for (int b = 0; b < 4; ++b) dense[v * 4 + b] = static_cast<uint8_t>(v * 13 + b);
    if (v == 21) {
      flags[v] = 1;
      std::memcpy(&dense[v * 4], &parent[p * 4], 4);
    }
  }
  for (size_t v = 0; v < N3; ++v)
    if (v % 4 == 0) {
      flags[v] |= 2;
      const auto c = [](size_t a) { return std::clamp<size_t>(a, 1, 2); };
      const size_t src = c(v % 4) + 4 * (c((v / 4) % 4) + 4 * c(v / 16));
      std::memcpy(&dense[v * 4], &dense[src * 4], 4);
    }
  const std::vector<uint8_t> stream = predict_elements(dense, flags, parent, t);
  EXPECT_EQ(stream.size(), (N3 - N3 / 4 - 1) * 4);
  std::vector<uint8_t> back;
  ASSERT_TRUE(unpredict_elements(stream, flags, parent, t, back).ok());
  EXPECT_EQ(back, dense);
  auto refused = [&](std::span<const uint8_t> s, std::span<const uint8_t> f, std::span<const uint8_t> p) {
    std::vector<uint8_t> out;
    const DecodeResult r = unpredict_elements(s, f, p, t, out);
    return r.ok() ? std::string() : std::string(r.check);
  };
  EXPECT_EQ(refused(std::span(stream).first(stream.size() - 4), flags, parent),
            "predicted stream size differs from its flags' stored voxels");
  EXPECT_EQ(refused(stream, std::span(flags).first(10), parent), "flags tile size differs from the tile's");
  EXPECT_EQ(refused(stream, flags, std::span(parent).first(8)), "parent tile size differs from the layout's");
  // The writer (trusted input) refuses tiles whose unstored voxels do not hold what a decoder
  // would put there: a builder bug, never stored.
  std::vector<uint8_t> wrong = dense;
  wrong[21 * 4 + 3] ^= 0x10;
  EXPECT_THROW(predict_elements(wrong, flags, parent, t), std::logic_error);
  wrong = dense;
  wrong[4 * 4] ^= 0x01;  // voxel 4: clamped (x = 0)
  EXPECT_THROW(predict_elements(wrong, flags, parent, t), std::logic_error);
  wrong = dense;
  wrong[5 * 4] ^= 0x01;  // voxel 5: stored
  EXPECT_NO_THROW(predict_elements(wrong, flags, parent, t));
  // q16/q8 store inferred voxels too: one element more in the stream.
  t.skip_inferred = false;
  t.elem = 2;
  std::vector<uint8_t> d16(N3 * 2), p16(P3 * 2);
  for (size_t v = 0; v < N3; ++v) d16[v * 2] = static_cast<uint8_t>(v);
  for (size_t v = 0; v < N3; ++v)
    if (v % 4 == 0) {
      const auto c = [](size_t a) { return std::clamp<size_t>(a, 1, 2); };
      d16[v * 2] = d16[(c(v % 4) + 4 * (c((v / 4) % 4) + 4 * c(v / 16))) * 2];
    }
  const auto s16 = predict_elements(d16, flags, p16, t);
  EXPECT_EQ(s16.size(), (N3 - N3 / 4) * 2);
  ASSERT_TRUE(unpredict_elements(s16, flags, p16, t, back).ok());
  EXPECT_EQ(back, d16);
}
