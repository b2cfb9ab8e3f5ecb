#pragma once
// Where each cell of a piece went at the first time of a series: its region and voxel at the
// max LoD, or "dropped" (centre outside --bounds), in the piece's cell order. The later times
// bin their values from this file instead of computing the centres and locating the cells
// again. One file per piece in the scratch directory:
//
//   record (10 bytes, little-endian, no header)
//   0   4   u32 region id (kDropped: the cell is not binned)
//   4   6   u16 voxel x, y, z at the max LoD
//   10  8   f64 the cell's weight (its volume), only in a build with --weights volume (18 bytes)
//
// The same layout as the head of a bucket record (bucket.hpp).
#include <array>
#include <cstdint>
#include <filesystem>
#include <span>
#include <vector>

#include "cfdtiles/tiler/scratch_file.hpp"

namespace cfdtiles::build {

struct Placement {
  uint32_t region = 0;
  std::array<uint16_t, 3> voxel{};
  double weight = 1;  // written and read only by weighted files
};
inline constexpr uint32_t kDropped = UINT32_MAX;
inline constexpr size_t kPlacementBytes = 10;

std::filesystem::path placement_path(const std::filesystem::path& dir, size_t piece);

class PlacementWriter {
 public:
  PlacementWriter(const std::filesystem::path& file, size_t buffer_bytes, bool weighted = false);
  void add(const Placement& p);
  void finish();  // flushes and closes
  uint64_t count() const { return count_; }

 private:
  ScratchFile file_;
  size_t record_;
  std::vector<uint8_t> buffer_;
  size_t fill_ = 0;
  uint64_t count_ = 0;
};

class PlacementReader {
 public:
  PlacementReader(const std::filesystem::path& file, size_t buffer_bytes, bool weighted = false);
  // The next n placements; throws std::runtime_error when the file holds fewer.
  std::span<const Placement> next(size_t n);
  bool at_end();  // every placement has been read

 private:
  bool refill();
  ScratchFile file_;
  size_t record_;
  std::vector<uint8_t> buffer_;
  size_t begin_ = 0, end_ = 0;
  std::vector<Placement> out_;
};

}  // namespace cfdtiles::build
