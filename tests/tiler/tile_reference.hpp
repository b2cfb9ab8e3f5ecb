#pragma once
// The tiles a dataset must hold, computed the plain way from cells (centre + values) for
// comparison with the builder's: each LoD's voxel is the mean of the cells whose centre the
// grid's rule puts in it (binned at that LoD directly, summed in long double), an empty voxel
// takes its parent's value and is flagged inferred, and a tile's halo voxel is the voxel of
// the region owning that global voxel at the same LoD, or the tile's own edge voxel
// (flagged clamped) where that region is empty or outside the grid.
#include <cstdint>
#include <map>
#include <vector>

#include <glm/vec3.hpp>

#include "cfdtiles/grid.hpp"

namespace cfdtiles::build::testing {

struct ReferenceCell {
  glm::dvec3 centre;
  std::vector<double> values;  // every quantity's components, in quantity order
};

class TileReference {
 public:
  TileReference(const RegionGrid& grid, int max_lod, int halo, std::vector<int> components,
                const std::vector<ReferenceCell>& cells);
  bool has_region(int64_t region) const { return levels_.count(region) > 0; }
  // Tile (region, quantity, lod): (z, y, x, component) order, halo included.
  std::vector<double> values(int64_t region, size_t quantity, int lod) const;
  std::vector<uint8_t> flags(int64_t region, int lod) const;

 private:
  struct Level {
    std::vector<double> values;  // voxel-major, all slots
    std::vector<uint8_t> inferred;
  };
  // The owner of tile voxel (i, j, k) of `region` at `lod`, and its local voxel; clamped
  // to the region itself when the owner has no cells.
  const Level& owner(int64_t region, int lod, int64_t i, int64_t j, int64_t k, size_t& voxel, bool& clamped) const;
  // f(level, voxel, clamped) for every voxel of the tile, halo included, in (z, y, x) order.
  template <class F>
  void for_each_voxel(int64_t region, int lod, F&& f) const;

  RegionGrid grid_;
  int max_lod_, halo_;
  std::vector<int> components_, offset_;
  int slots_ = 0;
  std::map<int64_t, std::vector<Level>> levels_;  // non-empty regions, per lod
};

}  // namespace cfdtiles::build::testing
