#pragma once
// An iso-surface of a dataset: the regions that can hold it are found from the manifest's
// per-LoD ranges, their tiles decoded, each region meshed (region_mesher.hpp) and the
// surfaces welded in a fixed order (mesh_merge.hpp).
//
// Bounded memory: regions are visited in layers across the grid's longest axis. A layer's
// cubes reach only the layers next to it, so the decoded tiles of three layers are held at
// most (tile_store.hpp: n^3 floats per region, twice with a colour quantity) besides the
// surface itself, which `max_triangles` bounds: the extraction stops once it has more.
// Within a layer the regions are meshed on `threads` threads; the output does not depend on
// their number.
#include <atomic>
#include <cstdint>
#include <glm/vec3.hpp>
#include <string>

#include "cfdtiles/isosurface/mesh_merge.hpp"
#include "cfdtiles/isosurface/request.hpp"
#include "cfdtiles/pack.hpp"

namespace cfdtiles::iso {

struct ExtractOptions {
  int threads = 1;
  uint64_t max_triangles = UINT64_MAX;
  const std::atomic<bool>* cancel = nullptr;  // set: stop soon, status cancelled
};

enum class ExtractStatus { ok, too_many_triangles, cancelled, damaged };

struct ExtractResult {
  ExtractStatus status = ExtractStatus::ok;
  IsoMesh mesh;
  glm::dvec3 origin{0.0};      // positions are relative to it (the manifest's origin)
  float color_min = 0, color_max = 0;  // range of mesh.colors (0, 0 when empty)
  uint64_t triangles_at_least = 0;     // too_many_triangles: how many it had when it stopped
  std::string error;                   // damaged: which tile and what
  int64_t regions_meshed = 0, tiles_decoded = 0;
  uint64_t peak_tile_bytes = 0;        // decoded tiles held at once
};

// A cheap upper guess from the manifest alone: 2 n^2 triangles (a plane across the region)
// for every region whose cubes' samples can straddle the value. A surface that folds inside
// a region has more; the extraction's own count is what max_triangles holds to.
uint64_t estimate_triangles(const Manifest& m, const ResolvedIso& r);

ExtractResult extract(const Manifest& m, const PackReader& pack, const ResolvedIso& r, const ExtractOptions& options);

}  // namespace cfdtiles::iso
