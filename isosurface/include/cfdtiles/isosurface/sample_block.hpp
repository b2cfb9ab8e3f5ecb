#pragma once
// The samples one region's cubes need, gathered from the region and its 26 neighbours.
//
// Samples are the voxel centres of the chosen LoD over the whole grid: global sample
// (I, J, K) is voxel I - ix * n of region ix along x (n = 2^lod), and so on. A region owns
// the cubes whose lowest corner is one of its voxels, so its last cubes along an axis reach
// the first voxel of the next region. Every sample is taken from the region that owns the
// voxel, never from a halo copy: with q8/q16 a halo voxel is re-quantised in its tile's own
// range and differs from the neighbour's value, and a sample shared by two regions must be
// one number for their surfaces to meet. So datasets with halo 0 and halo 1 give the same
// surface. The block spans local voxels -1 .. n+1 per axis (the gradient at a cube's far
// corner needs one sample more); samples of empty or absent regions have no data.
//
// Layout: B = n + 3 per axis, local voxel i at i + 1, x fastest.
#include <array>
#include <cstdint>
#include <vector>

#include "cfdtiles/isosurface/tile_store.hpp"

namespace cfdtiles::iso {

struct SampleBlock {
  int64_t n = 0, stride = 0;        // voxels per region axis, n + 3
  std::vector<float> values;        // stride^3
  std::vector<uint8_t> has;         // 1 where the sample has data
  bool all = false;                 // every sample has data (no test needed)

  size_t at(int64_t i, int64_t j, int64_t k) const {
    return static_cast<size_t>(((k + 1) * stride + j + 1) * stride + i + 1);
  }
};

// Fills `block` for region `region` from `tiles`, which must hold (filled) every non-empty
// region of the 3 x 3 x 3 neighbourhood.
void gather_block(const Manifest& m, const TileStore& tiles, int lod, int64_t region, SampleBlock& block);

// The regions whose tiles gather_block(region) reads (non-empty ones of the neighbourhood).
std::vector<int64_t> block_regions(const Manifest& m, int64_t region);

}  // namespace cfdtiles::iso
