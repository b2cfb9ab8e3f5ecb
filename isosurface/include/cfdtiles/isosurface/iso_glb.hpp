#pragma once
// An extracted iso-surface as binary glTF 2.0 (shared/include/cfdtiles/glb.hpp for the
// container). The same result and request give the same bytes: the CLI's file and the
// server's body are one function of them.
//
// Layout (buffer 0, tightly packed, in this order; one bufferView each):
//   POSITION  float32 VEC3, relative to the node's translation (with min/max)
//   NORMAL    float32 VEC3, unit, towards higher values of the quantity
//   _VALUE    float32 SCALAR, the colour quantity at the vertex (only with colorBy)
//   indices   uint32 SCALAR, 3 per triangle, front faces towards higher values
// One scene, one node "isosurface" whose `translation` is the dataset's origin (float64 in
// the JSON, so large coordinates keep their precision), one mesh with one triangle
// primitive and a double-sided material. The node's `extras` hold the request (quantity,
// value, lod, time, bounds, colorBy); the primitive's the same and, with colorBy,
// `colorRange` [min, max] of _VALUE. An empty surface has the node without a mesh and no
// buffer.
#include <string>

#include "cfdtiles/isosurface/extract.hpp"

namespace cfdtiles::iso {

// Throws std::length_error past the 4 GiB GLB limit.
std::string iso_glb(const Manifest& m, const ResolvedIso& r, const ExtractResult& result);

}  // namespace cfdtiles::iso
