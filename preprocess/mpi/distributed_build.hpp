#pragma once
// `cfdtiles-preprocess-mpi build`: the serial build's stages (preprocess/tiler) spread over
// MPI ranks, with the serial build's output (tiles.pack and tiles.idx byte-identical; the
// manifest differs in its build record only):
//   1. read + bin: each rank bins its share of the pieces (rank_share) with bin_cells; the
//      region counts and ranges are reduced exactly (integer sums, min/max);
//   2. exchange: partitions of consecutive regions go to the ranks in ascending blocks; each
//      bucket file moves to its partition's rank (exchange_ranges), keeping the serial piece
//      order, so each region accumulates its cells in the serial order (same sums);
//   3. halo: each rank builds its regions' pyramids and boundary parts (publish_parts), and
//      receives the parts of the regions within one region layer of its block;
//   4. tiles: each rank encodes its regions (write_tiles) into a segment, the segments go into
//      the shared pack in rank order (shared_pack); rank 0 writes the index, geometry.glb and
//      manifest.json and renames the dataset into place once every rank has succeeded.
// Progress is shown by rank 0 (its own share of each phase).
#include <cstdint>
#include <vector>

#include "cfdtiles/tiler/build_pipeline.hpp"

namespace cfdtiles::mpi {

// What one rank did (rank 0 gathers every rank's for the summary and the build record).
struct RankFigures {
  double derive = 0, read = 0, bin = 0, exchange = 0, halo_exchange = 0, lod = 0, write = 0, pack_copy = 0, total = 0;
  uint64_t exchange_sent = 0, exchange_received = 0, halo_sent = 0, halo_received = 0, pack_bytes = 0;
  int64_t pieces = 0, cells_read = 0, regions_built = 0;
  // Derived quantities: the pieces whose mesh this rank passed over (its own and those across
  // their processor patches) and their cells, over the times.
  int64_t derive_pieces = 0, derive_cells = 0;
  int64_t exchange_rounds = 0;  // of the bucket exchange, the most of any time
  uint64_t peak_rss = 0;
};

// How bucket files reach their partitions' ranks: as hard links where every rank sees every
// rank's scratch on one file system (no copy), else through MPI; or always through MPI.
enum class Exchange { links_where_shared, mpi };

struct DistributedResult {
  build::BuildResult build;
  std::vector<RankFigures> ranks;  // rank 0 only
};

// Collective. `piece_cells[i]`: cells of piece i (for progress); `my_bounds`: the bounding box of
// this rank's pieces' points (unused with --bounds); `geometry` is read by rank 0 only. Throws
// CollectiveError (comm.hpp) on every rank for a failure every rank knows of.
DistributedResult run_distributed_build(const build::CellSource& cells, const std::vector<int64_t>& piece_cells,
                                        const build::GeometrySource* geometry, const build::SourceInfo& info,
                                        const build::BuildOptions& options,
                                        Exchange exchange = Exchange::links_where_shared);

}  // namespace cfdtiles::mpi
