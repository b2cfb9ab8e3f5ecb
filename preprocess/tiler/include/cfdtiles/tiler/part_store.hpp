#pragma once
// Scratch file of every non-empty region's boundary parts (see halo.hpp), written in the
// halo pass and read while the final tiles are assembled. Records have a fixed size, so a
// region's record sits at index * record_bytes and threads write without coordination.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "cfdtiles/tiler/halo.hpp"
#include "cfdtiles/tiler/scratch_file.hpp"

namespace cfdtiles::build {

class PartStore {
 public:
  PartStore(const std::filesystem::path& path, int max_lod, int slots);
  void put(int64_t index, const std::vector<uint8_t>& record);
  // The neighbour record of direction t: the part `26 - t` of the region in `index`.
  void get_facing(int64_t index, int t, std::vector<uint8_t>& out) const;

 private:
  ScratchFile file_;
  int max_lod_, slots_;
  uint64_t record_bytes_;
};

}  // namespace cfdtiles::build
