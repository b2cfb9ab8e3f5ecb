#include "cfdtiles/tile_predict.hpp"

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace cfdtiles {
namespace {

constexpr uint8_t kInferred = 1, kClamped = 2;

// The parent voxel of tile index i along one axis (floor division: the halo's -1 maps to -1).
inline int64_t parent_index(int64_t i, int halo) {
  const int64_t local = i - halo;
  return (local >= 0 ? local / 2 : -((1 - local) / 2)) + halo;
}

inline void xor_into(uint8_t* dst, const uint8_t* a, const uint8_t* b, size_t bytes) {
  for (size_t k = 0; k < bytes; ++k) dst[k] = static_cast<uint8_t>(a[k] ^ b[k]);
}

// One voxel's elements equal. The common sizes are spelled out so that each compare is inlined
// (a memcmp call per voxel cost as much as the rest of the writer's loop).
inline bool same_bytes(const uint8_t* a, const uint8_t* b, size_t bytes) {
  switch (bytes) {
    case 1: return a[0] == b[0];
    case 2: return std::memcmp(a, b, 2) == 0;
    case 4: return std::memcmp(a, b, 4) == 0;
    case 6: return std::memcmp(a, b, 6) == 0;
    case 8: return std::memcmp(a, b, 8) == 0;
    case 12: return std::memcmp(a, b, 12) == 0;
    case 16: return std::memcmp(a, b, 16) == 0;
    default: return std::memcmp(a, b, bytes) == 0;
  }
}

// Calls visit(v, p, kind) for every voxel v of the tile with its parent voxel p; kind 0 =
// stored, 1 = from the parent, 2 = clamped (visited after all others, with p = own source).
template <class Visit>
void for_each_voxel(std::span<const uint8_t> flags, const PredictLayout& t, Visit&& visit) {
  const int64_t N = t.side(), P = t.parent_side(), h = t.halo, n = t.n;
  for (int64_t k = 0; k < N; ++k) {
    const int64_t pk = parent_index(k, t.halo);
    for (int64_t j = 0; j < N; ++j) {
      const int64_t pj = parent_index(j, t.halo);
      const int64_t row = N * (j + N * k), prow = P * (pj + P * pk);
      for (int64_t i = 0; i < N; ++i) {
        const auto v = static_cast<size_t>(row + i);
        const uint8_t f = flags[v];
        if (f & kClamped) continue;
        const auto p = static_cast<size_t>(prow + parent_index(i, t.halo));
        visit(v, p, (f & kInferred) && t.skip_inferred ? 1 : 0);
      }
    }
  }
  for (int64_t k = 0; k < N; ++k)
    for (int64_t j = 0; j < N; ++j)
      for (int64_t i = 0; i < N; ++i) {
        const auto v = static_cast<size_t>(i + N * (j + N * k));
        if (!(flags[v] & kClamped)) continue;
        const int64_t ci = std::clamp(i, h, h + n - 1), cj = std::clamp(j, h, h + n - 1),
                      ck = std::clamp(k, h, h + n - 1);
        visit(v, static_cast<size_t>(ci + N * (cj + N * ck)), 2);
      }
}

}  // namespace

bool skips_inferred(Encoding e) { return e == Encoding::f32 || e == Encoding::f16; }

std::vector<uint8_t> predict_elements(std::span<const uint8_t> elements, std::span<const uint8_t> flags,
                                      std::span<const uint8_t> parent, const PredictLayout& t) {
  const size_t vb = t.elem * static_cast<size_t>(t.components);
  const size_t pv = static_cast<size_t>(t.parent_side() * t.parent_side() * t.parent_side());
  if (t.n < 2 || elements.size() != t.voxels() * vb || flags.size() != t.voxels() || parent.size() != pv * vb)
    throw std::logic_error("predict_elements: sizes do not match the tile layout");
  std::vector<uint8_t> out;
  out.reserve(elements.size() / 4);
  for_each_voxel(flags, t, [&](size_t v, size_t p, int kind) {
    const uint8_t* e = elements.data() + v * vb;
    if (kind == 0) {
      const size_t at = out.size();
      out.resize(at + vb);
      xor_into(out.data() + at, e, parent.data() + p * vb, vb);
    } else if (kind == 1) {
      if (!same_bytes(e, parent.data() + p * vb, vb))
        throw std::logic_error("predict_elements: an inferred voxel differs from its parent");
    } else if (!same_bytes(e, elements.data() + p * vb, vb)) {
      throw std::logic_error("predict_elements: a clamped halo voxel differs from its source");
    }
  });
  return out;
}

DecodeResult unpredict_elements(std::span<const uint8_t> stream, std::span<const uint8_t> flags,
                                std::span<const uint8_t> parent, const PredictLayout& t, std::vector<uint8_t>& out) {
  if (t.n < 2 || t.components < 1 || t.elem == 0) return {std::errc::invalid_argument, "predicted tile at LoD 0"};
  const size_t vb = t.elem * static_cast<size_t>(t.components);
  const size_t pv = static_cast<size_t>(t.parent_side() * t.parent_side() * t.parent_side());
  if (flags.size() != t.voxels()) return {std::errc::invalid_argument, "flags tile size differs from the tile's"};
  if (parent.size() != pv * vb) return {std::errc::invalid_argument, "parent tile size differs from the layout's"};
  size_t stored = 0;
  for (const uint8_t f : flags)
    if (!(f & kClamped) && !((f & kInferred) && t.skip_inferred)) ++stored;
  if (stream.size() != stored * vb)
    return {std::errc::invalid_argument, "predicted stream size differs from its flags' stored voxels"};
  try {
    out.resize(t.voxels() * vb);
  } catch (const std::bad_alloc&) {
    return {std::errc::not_enough_memory, "no memory for the tile"};
  }
  const uint8_t* s = stream.data();
  for_each_voxel(flags, t, [&](size_t v, size_t p, int kind) {
    uint8_t* dst = out.data() + v * vb;
    if (kind == 0) {
      xor_into(dst, s, parent.data() + p * vb, vb);
      s += vb;
    } else if (kind == 1) {
      std::memcpy(dst, parent.data() + p * vb, vb);
    } else {
      std::memcpy(dst, out.data() + p * vb, vb);
    }
  });
  return {};
}

}  // namespace cfdtiles
