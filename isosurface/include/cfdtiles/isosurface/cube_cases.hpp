#pragma once
// The marching-cubes case table: for each of the 256 sign patterns of a cube's corners, the
// triangles (as cube edges) that separate the corners at or above the iso value ("high")
// from those below. It is derived once from one rule per cube face instead of being typed in:
// on a face, a contour segment runs from each low-to-high crossing to the next crossing
// counter-clockwise, so where a face has two diagonal high corners (the ambiguous face) the
// high corners are cut off separately. Both cubes that share a face see the same four corner
// signs and so draw the same segments on it: the surface has no cracks between cubes. The
// segments of all faces close into loops, each fanned into triangles, wound so that the
// front (counter-clockwise) side faces the high corners.
//
// Corner c of the unit cube is at (c & 1, (c >> 1) & 1, (c >> 2) & 1). Edge e runs along
// axis a = e / 4 from the corner with that axis' bit 0 to the one with it 1; the two other
// coordinates are the bits of e % 4, lower axis first (x edges: y, z; y edges: x, z; z edges:
// x, y).
#include <array>
#include <cstdint>

namespace cfdtiles::iso {

inline constexpr int kMaxCaseTriangles = 12;

struct CubeCase {
  uint8_t triangles = 0;
  std::array<std::array<uint8_t, 3>, kMaxCaseTriangles> edges{};
};

// Index: bit c set when corner c is high.
const std::array<CubeCase, 256>& cube_cases();

// The two corners of edge e (lower first).
std::array<int, 2> edge_corners(int edge);

}  // namespace cfdtiles::iso
