#pragma once
// Region grid maths (docs/design.md "Region grid"; thesis eq. 3.3/3.4, alg. 5.2) and LoD tile
// geometry. Pure functions on doubles; used by the preprocessor, the server and tests.
#include <array>
#include <cstdint>
#include <glm/vec3.hpp>
#include <optional>
#include <string>

namespace cfdtiles {

struct Box {
  glm::dvec3 min{0.0};
  glm::dvec3 max{0.0};
  glm::dvec3 extent() const { return max - min; }
  glm::dvec3 centre() const { return 0.5 * (min + max); }
};

// Coordinate tolerance (docs/accuracy.md, "Translation invariance"). A coordinate is known
// only to a few ulps of its magnitude: a mesh point moved by 1e7 m is rounded to ~1.9e-9 m,
// a cell centre and a region boundary computed from such points carry a few roundings more.
// Every decision the grid takes on a coordinate (how many regions an extent holds, which
// region and voxel a point falls in) therefore treats values within
//   tol = kCoordinateUlps * DBL_EPSILON * max(|min|, |max|)
// (min/max = the study area's bounds on that axis) of a tie as the tie, and breaks every tie
// upwards, so that a case and the same case translated give the same grid and bins.
// 32 ulps: the point rounding (1/2 ulp per bound), the centre (pyramid weighting, a few ulps)
// and the boundary (min + L*i/n, ~2 ulps) with room to spare; at 1e7 m it is 7.1e-8 m.
inline constexpr double kCoordinateUlps = 32;
double coordinate_tolerance(double min, double max);

// Caps that keep a dataset servable; `plan` and `build` refuse to go past them.
inline constexpr int64_t kMaxRegions = 1'000'000;
inline constexpr int kMaxLod = 9;  // 512^3 voxels per tile; with halo 514^3*12 B ~ 1.6 GB for a vector

struct RegionGrid {
  Box bounds;                            // study area
  double requested_size = 0;             // m
  std::array<int64_t, 3> dims{1, 1, 1};  // nx, ny, nz
  glm::dvec3 size{0.0};                  // actual region size per axis

  // n_d = max(1, round_half_away(L_d / m)); size_d = L_d / n_d. A zero-length axis (2D case)
  // gets one region of size 0. The rounding is decided with the axis tolerance: L_d / m rounds
  // up when its fractional part is >= 1/2 - tolerance_d / m, so an extent that is k + 1/2
  // regions long gets k + 1 regions at any offset, though max - min at 1e7 m is a few 1e-9
  // off (without it 0.02 / 0.008 gave 3 at the origin and 2 at 1e7). Throws
  // std::invalid_argument for m <= 0, non-finite input, or a region count past kMaxRegions
  // (the message states the cap and the count).
  static RegionGrid make(const Box& bounds, double m);

  int64_t count() const { return dims[0] * dims[1] * dims[2]; }
  int64_t id(int64_t ix, int64_t iy, int64_t iz) const { return ix + iy * dims[0] + iz * dims[0] * dims[1]; }
  std::array<int64_t, 3> index(int64_t id) const;
  // coordinate_tolerance() of each axis of the bounds.
  glm::dvec3 tolerance() const;
  // Whether p lies in the bounds widened by tolerance() (NaN: false).
  bool contains(const glm::dvec3& p) const;
  // Region of a point: clamp(floor((x - min)/size), 0, n-1) per axis, settled against the
  // exact boundaries: index i is the last one with x >= boundary_i - tolerance, so a point on
  // a boundary, or within the tolerance below it, belongs to the upper region at any offset.
  std::array<int64_t, 3> locate(const glm::dvec3& p) const;
  int64_t region_of(const glm::dvec3& p) const;
  Box region_box(int64_t id) const;
};

// Voxels per axis of a tile at `lod` with `halo` (0/1): 2^lod + 2*halo.
constexpr int64_t tile_edge(int lod, int halo) { return (int64_t{1} << lod) + 2 * halo; }
constexpr int64_t tile_voxels(int lod, int halo) {
  int64_t n = tile_edge(lod, halo);
  return n * n * n;
}

// Voxel of a point inside its region at `lod` (region-local, no halo), clamped to [0, 2^lod).
// Same rule as locate() with the grid's tolerance (not the voxel's): a centre on a voxel face,
// or within tolerance() below it, goes to the upper voxel. The voxel faces of LoD d are those
// of LoD d+1 bit for bit, so voxel_of(d) == voxel_of(d+1) / 2 for every point.
std::array<int64_t, 3> voxel_of(const RegionGrid& g, int64_t region, int lod, const glm::dvec3& p);

// n slabs of one axis, [edge(i) - tol, edge(i+1) - tol) with edge(i) = min + (max-min)*i/n
// (edge(0) = min, edge(n) = max exactly; the last slab is closed): the rule of locate() and
// voxel_of(), with the constants of an axis computed once.
struct AxisSlabs {
  AxisSlabs() = default;
  AxisSlabs(double min, double max, int64_t n, double tol);
  // The slab of x, clamped to [0, n) (NaN: 0).
  int64_t locate(double x) const;
  double min = 0, max = 0, tol = 0, length = 0, slabs = 1, margin = 0;
  int64_t n = 1;
};

// region_of() and voxel_of(g, region, lod, p) for a stream of points, identical to them: the
// axes are set up once, and the voxel axes of the last region are kept (cells come in mesh
// order, and most follow one of the same region).
class PointBinner {
 public:
  PointBinner(const RegionGrid& g, int lod);
  struct Bin {
    int64_t region;
    std::array<int64_t, 3> voxel;
  };
  Bin bin(const glm::dvec3& p);

 private:
  const RegionGrid& grid_;
  int lod_;
  glm::dvec3 tol_;
  std::array<AxisSlabs, 3> regions_;
  std::array<AxisSlabs, 3> voxels_;
  int64_t last_region_ = -1;
};

// Checks a max LoD against kMaxLod; throws std::invalid_argument naming the tile size.
void check_max_lod(int max_lod, int halo, int components);

}  // namespace cfdtiles
