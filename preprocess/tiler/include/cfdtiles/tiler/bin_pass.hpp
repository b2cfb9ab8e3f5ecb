#pragma once
// Pass 1 (per time): stream every piece once, check values, locate each cell's region and
// voxel at the max LoD (or take them from the first time's placement files), and append it
// to the bucket files (bucket.hpp). Pieces are read in parallel, each into its own files.
// Also gathers what the manifest needs from the cells: per-region counts, global min/max per
// quantity, NaN/Inf counts.
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "cfdtiles/tiler/bucket.hpp"
#include "cfdtiles/tiler/cell_source.hpp"
#include "cfdtiles/tiler/lod_builder.hpp"
#include "cfdtiles/tiler/memory_plan.hpp"
#include "cfdtiles/tiler/progress.hpp"
#include "cfdtiles/grid.hpp"

namespace cfdtiles::build {

struct BinResult {
  std::vector<std::vector<uint64_t>> records;  // [piece][partition]
  std::vector<int64_t> region_cells;           // per region id
  std::vector<int64_t> invalid;                // per quantity: cells with a NaN/Inf component
  std::vector<std::vector<double>> min, max;   // per quantity: {v} or {x, y, z, |v|}
  int64_t cells_read = 0, cells_binned = 0, cells_skipped = 0, cells_outside = 0;
  uint64_t bucket_bytes = 0;
  double seconds = 0, read_seconds = 0, bin_seconds = 0;  // wall; read/bin split by thread time
};

// Where the cells' regions and voxels come from (placement_file.hpp): located from their
// centres (one time), located and recorded (the first time of a series), or replayed from
// the record (the later times, which read values only).
enum class Placing { locate, locate_and_record, replay };

struct BinSettings {
  int max_lod = 0;
  bool drop_outside = false;  // --bounds given: cells whose centre is outside are dropped
  Placing placing = Placing::locate;
  size_t time = 0;        // the source's time to read (replay only)
  std::string time_name;  // for messages
};

BinResult bin_cells(const CellSource& source, const RegionGrid& grid, const ValueLayout& layout,
                    const Partitioning& partitions, const MemoryPlan& plan, const BinSettings& settings,
                    const std::filesystem::path& scratch, Progress& progress);

}  // namespace cfdtiles::build
