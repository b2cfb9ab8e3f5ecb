#pragma once
// One time of the distributed build (distributed_build.hpp, steps 1-4 but the index).
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "cfdtiles/tiler/bin_pass.hpp"
#include "cfdtiles/tiler/options.hpp"
#include "cfdtiles/tiler/series_stats.hpp"
#include "cfdtiles/tiler/tile_encoder.hpp"
#include "distributed_build.hpp"
#include "rank_share.hpp"
#include "shared_pack.hpp"

namespace cfdtiles::mpi {

// Built once, shared by the times (the serial pipeline's Series, per rank).
struct TimeSeries {
  const RegionGrid* grid;
  const build::ValueLayout* layout;
  const build::Partitioning* partitions;
  const build::MemoryPlan* plan;
  std::filesystem::path scratch;  // this rank's
  build::TileSettings settings;
  std::vector<int64_t> nonempty_index;  // from the first time
  int64_t nonempty = 0;
  size_t pieces = 0;  // of the whole source
  PieceShare share;   // this rank's
  int max_lod = 0;
  uint64_t round_bytes = 1 << 20;  // per peer and exchange round (exchange.hpp)
  uint64_t derive_memory = 0;
  unsigned derive_threads = 1;
  // Every rank's scratch, where each rank sees all of them on one file system (bucket files are
  // then handed over as hard links); empty: they go through MPI.
  std::vector<std::filesystem::path> linked_scratch;
};

// `after_read`, if set, runs on every rank once its share of time t is read and binned, inside
// that step's collective (an exception there is every rank's error).
void build_time(const build::CellSource& mine, size_t t, const std::string& name, TimeSeries& s,
                const build::BuildOptions& o, SharedPack& pack, build::SeriesStats& series, build::Progress& progress,
                build::BuildResult& r, RankFigures& fig, const std::function<void()>& after_read = {});

}  // namespace cfdtiles::mpi
