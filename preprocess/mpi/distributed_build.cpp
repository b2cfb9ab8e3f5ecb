#include "distributed_build.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <optional>
#include <stdexcept>
#include <thread>

#include "cfdtiles/tiler/append_base.hpp"
#include "cfdtiles/tiler/build_steps.hpp"
#include "cfdtiles/tiler/dataset_writer.hpp"
#include "cfdtiles/tiler/memory_plan.hpp"
#include "comm.hpp"
#include "distributed_time.hpp"

namespace cfdtiles::mpi {
namespace fs = std::filesystem;
using namespace cfdtiles::build;
namespace {
using clock = std::chrono::steady_clock;
double since(clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); }

nlohmann::json figures_json(const std::vector<RankFigures>& ranks) {
  nlohmann::json out = nlohmann::json::array();
  for (const RankFigures& f : ranks)
    out.push_back({{"pieces", f.pieces},
                   {"cells_read", f.cells_read},
                   {"regions_built", f.regions_built},
                   {"derive_pieces", f.derive_pieces},
                   {"derive_cells", f.derive_cells},
                   {"exchange_rounds", f.exchange_rounds},
                   {"seconds",
                    {{"derive", f.derive},
                     {"read", f.read},
                     {"bin", f.bin},
                     {"exchange", f.exchange},
                     {"halo_exchange", f.halo_exchange},
                     {"lod", f.lod},
                     {"write", f.write},
                     {"pack_copy", f.pack_copy},
                     {"total", f.total}}},
                   {"bytes",
                    {{"exchange_sent", f.exchange_sent},
                     {"exchange_received", f.exchange_received},
                     {"halo_sent", f.halo_sent},
                     {"halo_received", f.halo_received},
                     {"pack", f.pack_bytes}}},
                   {"peak_rss_bytes", f.peak_rss}});
  return out;
}

// Every rank's scratch directory, where each rank sees all of them on its own scratch's file
// system (one machine, or the default scratch inside OUT on a cluster's shared file system):
// bucket files can then be linked instead of sent. Empty where any rank does not, or when
// links are not wanted.
std::vector<fs::path> linked_scratch(const fs::path& mine, bool wanted) {
  if (!wanted) return {};  // the same option on every rank
  const World w = world();
  std::string joined;
  {
    const std::string me = mine.string();
    std::vector<uint64_t> sizes;
    const std::vector<uint8_t> all = gather(std::vector<uint8_t>(me.begin(), me.end()), sizes);
    size_t at = 0;
    for (uint64_t n : sizes) {
      joined.append(all.begin() + static_cast<std::ptrdiff_t>(at), all.begin() + static_cast<std::ptrdiff_t>(at + n));
      joined.push_back('\0');
      at += n;
    }
  }
  joined = broadcast(joined);
  std::vector<fs::path> dirs;
  for (size_t at = 0; at < joined.size();) {
    const size_t end = joined.find('\0', at);
    dirs.emplace_back(joined.substr(at, end - at));
    at = end + 1;
  }
  struct stat own {};
  bool sees_all = dirs.size() == static_cast<size_t>(w.size) && ::stat(mine.c_str(), &own) == 0;
  for (const fs::path& d : dirs) {
    struct stat st {};
    sees_all = sees_all && ::stat(d.c_str(), &st) == 0 && S_ISDIR(st.st_mode) && st.st_dev == own.st_dev;
  }
  if (sum(static_cast<int64_t>(sees_all ? 0 : 1)) != 0) dirs.clear();
  return dirs;
}

}  // namespace

DistributedResult run_distributed_build(const CellSource& cells, const std::vector<int64_t>& piece_cells,
                                        const GeometrySource* geometry, const SourceInfo& info,
                                        const BuildOptions& o, Exchange exchange) {
  const auto start = clock::now();
  const World w = world();
  const auto& qs = cells.quantities();
  const Manifest* base = o.append ? &*o.append : nullptr;
  collective([&] {
    check_options(o, qs);
    if (base) check_append_base(*base, cells, o);
    if (info.times.size() != cells.time_count())
      throw std::invalid_argument("the source holds " + std::to_string(cells.time_count()) + " times, named " +
                                  std::to_string(info.times.size()));
    if (o.weights == "volume" && !cells.weights())
      throw std::invalid_argument("--weights volume: the source gives no cell volumes (they come with --centres openfoam)");
  });
  const RegionGrid grid =
      base ? base->grid : RegionGrid::make(o.bounds ? *o.bounds : info.point_bounds, o.region_size);
  std::vector<int> comps;
  for (const auto& q : qs) comps.push_back(q.components);
  const ValueLayout layout(comps, o.weights == "volume");
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const PieceShare share = piece_share(cells.piece_count(), w.rank, w.size);
  int64_t my_cells = 0;
  for (size_t i = share.first; i < share.first + share.count; ++i) my_cells += piece_cells.at(i);
  const PieceSubset mine(cells, share, my_cells);
  // The plan (and so the partitioning every rank must share) from the largest share of pieces.
  const size_t most_pieces = (cells.piece_count() + static_cast<size_t>(w.size) - 1) / static_cast<size_t>(w.size);
  MemoryPlan plan;
  collective([&] {
    plan = plan_memory(o.memory_budget, threads, most_pieces, grid.count(), o.max_lod, layout.record_slots(), o.halo,
                       cells.computes(), w.size);
  });
  const Partitioning partitions{grid.count(), plan.regions_per_partition};

  DistributedResult out;
  BuildResult& r = out.build;
  RankFigures fig;
  fig.pieces = static_cast<int64_t>(share.count);
  r.regions = grid.count();
  r.read_threads = plan.read_threads;
  r.lod_threads = plan.lod_threads;
  r.regions_per_partition = plan.regions_per_partition;
  r.input_bytes = info.input_bytes;
  r.cells = cells.cell_count();
  if (base) r.times_kept = base->times.size();
  Progress progress(o.progress && w.root());

  // Rank 0 owns the dataset directory (and its lock); every rank writes into it. An extended
  // dataset's pack is copied in first, under the lock.
  std::optional<DatasetWriter> dataset;
  std::string temp;
  collective([&] {
    if (!w.root()) return;
    dataset.emplace(o.out, o.force || base);
    temp = dataset->temp_dir().string();
    if (base) take_over_dataset(dataset->out(), *base, dataset->temp_dir(), progress);
  });
  temp = broadcast(temp);
  const fs::path scratch =
      o.temp_dir.empty() ? fs::path(temp) / (".scratch-" + std::to_string(w.rank))
                         : o.temp_dir / ("cfdtiles-build-" + std::to_string(::getpid()) + "-" + std::to_string(w.rank));
  struct Remove {
    fs::path p;
    ~Remove() {
      std::error_code ec;
      fs::remove_all(p, ec);
    }
  } remove_scratch{scratch};
  collective([&] { fs::create_directories(scratch); });
  std::optional<SharedPack::Base> extended;
  if (base) extended = SharedPack::Base{dataset ? dataset->out() : o.out, base};  // read by rank 0
  SharedPack pack{fs::path(temp), extended};
  SeriesStats series = base ? SeriesStats(*base) : SeriesStats(qs.size());

  TimeSeries s{&grid, &layout, &partitions, &plan, scratch, {}, {}, 0, cells.piece_count(), share, o.max_lod,
               std::max<uint64_t>(o.memory_budget / 4 / static_cast<uint64_t>(w.size), 1 << 16), o.memory_budget / 2,
               static_cast<unsigned>(threads), {}};
  s.linked_scratch = linked_scratch(scratch, exchange == Exchange::links_where_shared);
  for (const auto& q : qs) s.settings.names.push_back(q.name);
  s.settings.encoding = o.encoding;
  s.settings.shuffle = o.shuffle;
  s.settings.predict = o.predict;
  s.settings.zstd_level = o.zstd_level;
  s.settings.halo = o.halo;
  if (base) {
    s.nonempty_index.assign(static_cast<size_t>(grid.count()), -1);
    for (const Region& reg : base->regions) s.nonempty_index[static_cast<size_t>(reg.id)] = s.nonempty++;
  }
  // geometry.glb by rank 0 once it has read its share of the first time: it has the fewest
  // pieces (piece_share), none with a reconstructed case, so it writes while the others still
  // read, instead of after every rank's tiles. An extended dataset keeps its own.
  std::vector<GeometryFile> walls;
  const std::function<void()> write_walls = [&] {
    if (!w.root() || base) return;
    const auto t_geo = clock::now();
    Manifest m;
    write_geometry(geometry, grid.bounds, scratch, dataset->temp_dir(), progress, m, r);
    walls = std::move(m.geometry);
    r.seconds_geometry = since(t_geo);
  };
  for (size_t t = 0; t < cells.time_count(); ++t) {
    s.settings.time = static_cast<uint32_t>(r.times_kept + t);
    if (cells.time_count() > 1 || base)
      progress.set_prefix("time " + info.times[t] + " (" + std::to_string(t + 1) + "/" +
                          std::to_string(cells.time_count()) + ") ");
    build_time(mine, t, info.times[t], s, o, pack, series, progress, r, fig, t == 0 ? write_walls : nullptr);
  }
  progress.set_prefix("");
  r.regions_nonempty = s.nonempty;
  r.pack_bytes = pack.finish();
  fig.total = since(start);
  fig.peak_rss = peak_rss_bytes();

  std::vector<uint8_t> mine_bytes(sizeof fig);
  std::memcpy(mine_bytes.data(), &fig, sizeof fig);
  std::vector<uint64_t> sizes;
  const std::vector<uint8_t> all = gather(mine_bytes, sizes);
  for (size_t i = 0; i + sizeof fig <= all.size(); i += sizeof fig) {
    RankFigures f;
    std::memcpy(&f, all.data() + i, sizeof f);
    out.ranks.push_back(f);
  }

  // Rank 0: manifest.json (as the serial build writes it); then, once every rank is known to
  // have succeeded, the rename into place.
  collective([&] {
    if (!w.root()) return;
    r.out = dataset->out();
    Manifest m;
    m.geometry = base ? base->geometry : walls;  // an extended dataset's linked by take_over_dataset
    m.input_bytes = extended_input_bytes(base, info);
    r.input_bytes = m.input_bytes;  // the reduction is the whole dataset's
    finish_manifest(m, r, o, info, grid, qs, series, s.nonempty_index, dataset->temp_dir(), start);
    m.build["ranks"] = figures_json(out.ranks);
    m.build["bucket_exchange"] = s.linked_scratch.empty() ? "mpi" : "links";
    dataset->write_file("manifest.json", to_json(m).dump(1) + "\n");
  });
  collective([&] {
    fs::remove_all(scratch);  // before the rename: the dataset holds no scratch
    fault_point("publish");
  });
  collective([&] {
    if (w.root()) dataset->commit();
  });
  return out;
}

}  // namespace cfdtiles::mpi
