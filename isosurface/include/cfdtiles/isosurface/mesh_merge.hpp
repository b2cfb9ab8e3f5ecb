#pragma once
// The regions' surfaces joined into one indexed mesh, in the order they are added (so the
// result does not depend on which thread meshed which region). Vertices with the same seam
// key (region_mesher.hpp) become one: the surface is welded across region faces. Normals
// left zero by a zero gradient (a flat field) take the area-weighted normal of their
// triangles, or +z when those have none.
#include <cstdint>
#include <unordered_map>
#include <vector>

#include "cfdtiles/isosurface/region_mesher.hpp"

namespace cfdtiles::iso {

struct IsoMesh {
  std::vector<float> positions;   // x y z per vertex, float32 relative to the origin
  std::vector<float> normals;     // unit x y z per vertex
  std::vector<float> colors;      // one per vertex, or empty
  std::vector<uint32_t> indices;  // 3 per triangle
  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return indices.size() / 3; }
};

class MeshMerger {
 public:
  explicit MeshMerger(bool colors) : colors_(colors) {}
  // Throws std::length_error past 2^32 - 1 vertices (32-bit indices).
  void add(const RegionMesh& region);
  IsoMesh finish();
  size_t triangle_count() const { return mesh_.triangle_count(); }
  size_t seam_vertices() const { return seams_.size(); }

 private:
  bool colors_;
  IsoMesh mesh_;
  std::unordered_map<uint64_t, uint32_t> seams_;  // key -> vertex
  std::vector<uint32_t> remap_;                   // region vertex -> mesh vertex
};

}  // namespace cfdtiles::iso
