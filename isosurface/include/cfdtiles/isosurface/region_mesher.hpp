#pragma once
// Marching cubes over the cubes one region owns (sample_block.hpp), with the case table of
// cube_cases.hpp.
//
// A vertex lies on a lattice edge, where the field crosses the iso value linearly between
// the edge's two samples (t = (value - f0) / (f1 - f0)). Within a region each edge's vertex
// is made once (the cubes are swept in z planes, the vertices of the two planes in reach
// kept in slots), so the region's surface is welded. A vertex closer to a sample than
// `snap` (a fraction of the edge) is put on the sample itself and shared by all the edges of
// that sample; a triangle that then has a repeated vertex is dropped. So no triangle is
// degenerate, nor too small for its corners to differ in float32. Vertices on the region's
// faces (those that cubes of another region also reach) carry a global key, by which the
// merge welds the seams (mesh_merge.hpp):
//   key = ((K * NY + J) * NX + I) * 4 + a
// for the edge from global sample (I, J, K) along axis a (0..2), a = 3 for the sample itself.
//
// Normals: the field's gradient (central differences of the samples, one-sided where a
// neighbour sample has no data) interpolated along the edge and normalised; they point to
// higher values, as the triangles' front faces do. A zero gradient gives a zero normal,
// replaced at the merge. The optional colour quantity is interpolated along the edge.
#include <array>
#include <cstdint>
#include <vector>

#include "cfdtiles/isosurface/sample_block.hpp"

namespace cfdtiles::iso {

struct RegionMesh {
  std::vector<float> positions;  // x y z per vertex, relative to the mesh origin
  std::vector<float> normals;    // x y z per vertex
  std::vector<float> colors;     // one per vertex when colouring
  std::vector<uint32_t> triangles;                       // 3 local vertex indices each
  std::vector<std::pair<uint32_t, uint64_t>> seam_keys;  // (vertex, global key) of face vertices
  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return triangles.size() / 3; }
  void clear();
};

// What the mesher needs to know about the lattice.
struct Lattice {
  std::array<int64_t, 3> samples{};  // global samples per axis (NX, NY, NZ)
  std::array<double, 3> first{};     // position of global sample 0 minus the mesh origin
  std::array<double, 3> spacing{};   // distance between samples
  std::array<int64_t, 3> lo{}, hi{}; // cubes with global lowest corner in [lo, hi) (bounds)
  float value = 0;                   // iso value (the samples are float32)
  double snap = 0;                   // fraction of an edge within which a vertex snaps
};

// Appends the surface of the region at global voxel offset `base` (its grid index * n) to
// `out` (cleared first). `color` may be nullptr.
void mesh_region(const Lattice& lattice, const std::array<int64_t, 3>& base, const SampleBlock& block,
                 const SampleBlock* color, RegionMesh& out);

}  // namespace cfdtiles::iso
