#pragma once
// Predicted tiles: a value tile of LoD d >= 1 stored as what its parent tile (LoD d-1, same
// time, region and quantity) and its flags tile (same key, quantity `_flags`) do not already
// say. Most voxels of fine LoDs hold no cell centre (they copy their parent's value), and a
// measured voxel with a single cell below its parent equals its parent: both cost nothing.
//
//   tile: N = 2^d + 2h voxels per axis (h = halo), x fastest, C components per voxel;
//   voxel v = (i, j, k), flags byte f = flags tile[v], parent voxel p(v) = per axis
//   floor((i - h) / 2) + h in the parent tile (whose halo holds the parents of the halo voxels)
//
//   f & clamped (2)                      nothing stored: the tile's own voxel at the clamped
//                                        index, once every other voxel is decoded
//   f & inferred (1), f32 or f16         nothing stored: parent[p(v)], element for element
//   otherwise                            C elements: element XOR parent element (bitwise)
//
//   stream = those elements in voxel order (then shuffled if the entry says so, and one zstd
//   frame like any tile; the entry's raw size is the stream's size). q16 and q8 store their
//   inferred voxels too: a parent's element is in the parent's range, not the tile's.
// LoD 0 tiles and `_flags` tiles are never predicted. Readers follow each entry's predicted
// bit, so which tiles are predicted is the writer's choice alone (choose_prediction below).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "cfdtiles/codec.hpp"

namespace cfdtiles {

struct PredictLayout {
  int64_t n = 1;       // voxels per axis inside the region: 2^lod, lod >= 1
  int halo = 0;        // 0 or 1
  int components = 1;  // per voxel
  size_t elem = 4;     // stored element bytes
  bool skip_inferred = true;
  int64_t side() const { return n + 2 * halo; }
  size_t voxels() const { return static_cast<size_t>(side() * side() * side()); }
  int64_t parent_side() const { return n / 2 + 2 * halo; }
};
// f32 and f16 tiles skip inferred voxels; quantised ones store them.
bool skips_inferred(Encoding e);

// The writer's choice. A client that holds nothing of a region fetches, for a predicted tile,
// its flags tile and its parent with the parent's own chain as well: prediction pays where the
// stream with those is smaller than the dense tile. Up to kPredictMeasuredMaxLod both frames are
// small enough to compress and compare (`chain`: the bytes the parent costs with its chain,
// `flags`: the flags tile's); so are finer tiles with at most 1/kPredictSparseVoxels of their
// voxels measured: their dense frames are runs of copies, fast to compress, and can be smaller
// than the stream with its chain. The other finer tiles, whose dense frames would be most of a
// build's compression time, are predicted where at least kPredictMinInferred of the region's
// voxels at that LoD are inferred (docs/performance.md, "Storage and the LoD pass").
inline constexpr int kPredictMeasuredMaxLod = 4;
inline constexpr int64_t kPredictSparseVoxels = 128;
inline constexpr double kPredictMinInferred = 0.35;
// Whether both frames of a tile of LoD `lod` with `inferred` of its (2^lod)^3 voxels inferred
// are compressed and compared (prediction_pays), rather than chosen by enough_inferred.
constexpr bool compare_frames(int lod, int64_t inferred) {
  const int64_t voxels = int64_t{1} << (3 * lod);
  return lod <= kPredictMeasuredMaxLod || (voxels - inferred) * kPredictSparseVoxels <= voxels;
}
// Whether a tile that compare_frames leaves out is predicted.
constexpr bool enough_inferred(int lod, int64_t inferred) {
  const double voxels = static_cast<double>(int64_t{1} << (3 * lod));
  return static_cast<double>(inferred) >= kPredictMinInferred * voxels;
}
// Whether a tile that compare_frames takes is predicted, from the frames' sizes.
constexpr bool prediction_pays(uint64_t predicted, uint64_t flags, uint64_t chain, uint64_t dense) {
  return predicted + flags + chain < dense;
}

// Encoder (trusted input): the dense elements of a tile -> its stream. Throws std::logic_error
// when an inferred voxel does not equal its parent (a builder bug, never silently stored).
std::vector<uint8_t> predict_elements(std::span<const uint8_t> elements, std::span<const uint8_t> flags,
                                      std::span<const uint8_t> parent, const PredictLayout& t);
// Decoder (untrusted input): stream + flags + the parent's dense elements -> dense elements.
DecodeResult unpredict_elements(std::span<const uint8_t> stream, std::span<const uint8_t> flags,
                                std::span<const uint8_t> parent, const PredictLayout& t, std::vector<uint8_t>& out);

}  // namespace cfdtiles
