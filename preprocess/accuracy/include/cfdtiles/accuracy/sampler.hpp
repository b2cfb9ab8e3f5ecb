#pragma once
// Sampling one LoD tile at a point, the two ways a client can: the nearest voxel (what the
// builder binned the point into) and trilinear interpolation using the halo, as a GPU
// texture with LINEAR filtering does.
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

}  // namespace cfdtiles::accuracy
