#pragma once
// Pass 2 (and 3): regions from their buckets, in parallel by partition.
//   publish_parts: each region's pyramid → its boundary parts into the PartStore (only
//                  needed with a halo); the pyramids are kept in ctx.cache while it has room.
//   write_tiles:   each region's pyramid + its neighbours' parts → encoded tiles, handed to
//                  the PackWriter strictly in region order (a worker that finishes early
//                  waits for its turn), so the pack is byte-identical for any thread count.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "cfdtiles/tiler/bin_pass.hpp"
#include "cfdtiles/tiler/part_store.hpp"
#include "cfdtiles/tiler/pyramid_cache.hpp"
#include "cfdtiles/tiler/tile_encoder.hpp"
#include "cfdtiles/pack.hpp"

namespace cfdtiles::build {

struct RegionPassContext {
  const RegionGrid* grid;
  const ValueLayout* layout;
  const Partitioning* partitions;
  const MemoryPlan* plan;
  const BinResult* bins;
  std::filesystem::path scratch;
  int max_lod = 0;
  std::vector<int64_t> nonempty_index;  // per region id: index among non-empty regions, -1 if empty
  int64_t nonempty = 0;
  PyramidCache* cache = nullptr;  // publish_parts keeps pyramids there for write_tiles
  // The partitions this pass builds, [first_partition, end_partition) (-1: to the last): a
  // distributed build gives each process its own block of consecutive partitions.
  int64_t first_partition = 0, end_partition = -1;
  int64_t partition_end() const { return end_partition < 0 ? partitions->count() : end_partition; }
};

struct TilePassResult {
  std::vector<Region> regions;  // ascending id
  uint64_t tiles = 0, stored_bytes = 0;
  double seconds = 0, lod_seconds = 0, write_seconds = 0;  // wall; split by thread time
};

double publish_parts(const RegionPassContext& ctx, PartStore& store, Progress& progress);
TilePassResult write_tiles(const RegionPassContext& ctx, const PartStore* store, const TileSettings& settings,
                           PackWriter& pack, Progress& progress);

}  // namespace cfdtiles::build
