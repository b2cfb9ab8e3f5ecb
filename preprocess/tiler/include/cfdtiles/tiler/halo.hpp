#pragma once
// The one-voxel halo (docs/design.md "Levels of detail and flags"; docs/dataset-format.md "Region grid and LoDs").
//
// A region's tile at LoD d with halo 1 has (2^d + 2)^3 voxels; the outer shell comes from
// the 26 neighbours (faces, edges, corners) at the same LoD, so trilinear sampling is
// continuous across regions. To build it without holding the neighbours' pyramids, each
// region first publishes its boundary "parts": for each direction D of the 26, the own
// voxels on the side facing D (a face, an edge line or a corner voxel), all LoDs, all
// quantities and flags. A neighbour that is empty or outside the grid is replaced by the
// tile's own edge voxel (clamp), flagged kFlagClamped.
//
// Direction index: (dx+1) + 3*(dy+1) + 9*(dz+1), 13 (no offset) excluded; the opposite of
// direction t is 26 - t.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

#include "cfdtiles/tiler/lod_builder.hpp"

namespace cfdtiles::build {

inline constexpr int kDirections = 27;  // index 13 unused
inline std::array<int, 3> direction_offset(int t) { return {t % 3 - 1, (t / 3) % 3 - 1, t / 9 - 1}; }
inline int direction_index(int dx, int dy, int dz) { return (dx + 1) + 3 * (dy + 1) + 9 * (dz + 1); }

// Sizes of the part toward direction t: per LoD, and all LoDs 0..max_lod together.
// A part at one LoD holds, for each quantity, voxels*components float32, then voxels flags.
uint64_t part_bytes(int lod, int t, int slots);
uint64_t part_record_bytes(int max_lod, int t, int slots);
uint64_t region_parts_bytes(int max_lod, int slots);         // all 26 directions
uint64_t part_record_offset(int max_lod, int t, int slots);  // of direction t in the region record

// The region record: the 26 parts (t ascending), each over LoDs 0..max_lod.
std::vector<uint8_t> extract_parts(const RegionPyramid& pyr, const ValueLayout& layout);

// The parts of a region's neighbours: part[t] is the record of the neighbour at direction t
// for its own direction 26 - t (the side that faces us); empty when there is no neighbour.
struct NeighbourParts {
  std::array<std::vector<uint8_t>, kDirections> part;
  bool present(int t) const { return !part[static_cast<size_t>(t)].empty(); }
};

// The tile of LoD `lod` of quantity q (values) and of the flags, halo `halo` (0/1).
// Values: N^3 * components floats, x fastest. Flags: N^3 bytes.
void assemble_values(const RegionPyramid& pyr, const ValueLayout& layout, const NeighbourParts& nb, int lod, size_t q,
                     int halo, std::vector<float>& out);
void assemble_flags(const RegionPyramid& pyr, const ValueLayout& layout, const NeighbourParts& nb, int lod, int halo,
                    std::vector<uint8_t>& out);

}  // namespace cfdtiles::build
