#pragma once
// Sampling one LoD tile at a point, the ways a client can: the nearest voxel (what the
// builder binned the point into), plain trilinear interpolation using the halo, as a GPU
// texture with LINEAR filtering does, and flag-aware trilinear, which leaves out the
// "inferred" voxels (no cell centre; value copied from the parent LoD) when it can.
#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <span>

#include "cfdtiles/grid.hpp"

namespace cfdtiles::accuracy {

struct TileGeometry {
  int lod = 0;
  int halo = 1;
  int components = 1;
  int64_t edge() const { return tile_edge(lod, halo); }
  size_t values() const { return static_cast<size_t>(tile_voxels(lod, halo)) * components; }
};

// Where a point falls in a region's tile, computed once per (cell, LoD) and shared by all
// quantities of that LoD.
struct SamplePoint {
  std::array<int64_t, 3> nearest{};   // tile voxel (halo included) the point was binned into
  std::array<int64_t, 3> lo{}, hi{};  // trilinear corner voxels per axis (tile coordinates)
  std::array<double, 3> frac{};       // weight of `hi` per axis
};

// Nearest voxel = voxel_of() (the builder's own binning) shifted by the halo. Trilinear:
// texel coordinate of region-local u in [0, 1] is t = h + u * 2^lod - 0.5, clamped into the
// tile; an axis of zero length (2D case) uses the nearest voxel with weight 0.
SamplePoint locate_sample(const RegionGrid& grid, const Box& region_box, int64_t region, const TileGeometry& g,
                          const glm::dvec3& p);

// out has g.components entries.
void sample_nearest(std::span<const float> tile, const TileGeometry& g, const SamplePoint& s, std::span<double> out);
void sample_trilinear(std::span<const float> tile, const TileGeometry& g, const SamplePoint& s, std::span<double> out);

// Flag-aware trilinear: of the 8 texels around the point, only those with a non-zero
// trilinear weight and the inferred bit (kFlagInferredBit) clear count; their weights are
// renormalised to sum to 1. When none of them is measured it is plain trilinear (the
// inferred values are then all there is). `flags` is the region's `_flags` tile at the same
// LoD as decoded (one value per texel, the u8 flag as a float), halo included: halo texels
// carry the neighbour region's flags, and a clamped halo texel (no neighbour) carries its
// own edge voxel's flags, so at the border this is clamp-to-edge like the value tile.
inline constexpr unsigned kFlagInferredBit = 1;
inline bool texel_measured(float flag) { return (static_cast<unsigned>(flag) & kFlagInferredBit) == 0; }
void sample_trilinear_measured(std::span<const float> tile, std::span<const float> flags, const TileGeometry& g,
                               const SamplePoint& s, std::span<double> out);

}  // namespace cfdtiles::accuracy
