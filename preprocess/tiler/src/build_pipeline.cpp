#include "cfdtiles/tiler/build_pipeline.hpp"

#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "cfdtiles/tiler/append_base.hpp"
#include "cfdtiles/tiler/bin_pass.hpp"
#include "cfdtiles/tiler/build_steps.hpp"
#include "cfdtiles/tiler/cancel.hpp"
#include "cfdtiles/tiler/dataset_writer.hpp"
#include "cfdtiles/tiler/glb_writer.hpp"
#include "cfdtiles/tiler/region_pass.hpp"
#include "cfdtiles/tiler/series_stats.hpp"

namespace cfdtiles::build {
namespace fs = std::filesystem;
namespace {
using clock = std::chrono::steady_clock;
double since(clock::time_point t) { return std::chrono::duration<double>(clock::now() - t).count(); }

// Scratch directory, removed on every exit path.
class ScratchDir {
 public:
  explicit ScratchDir(fs::path p) : path_(std::move(p)) {
    std::error_code ec;
    fs::create_directories(path_, ec);
    if (ec) throw std::runtime_error("cannot create the scratch directory " + path_.string() + ": " + ec.message());
  }
  ~ScratchDir() { remove(); }
  void remove() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace

void check_options(const BuildOptions& o, const std::vector<QuantitySpec>& qs) {
  if (o.halo != 0 && o.halo != 1) throw std::invalid_argument("--halo must be 0 or 1, got " + std::to_string(o.halo));
  if (o.zstd_level < 1 || o.zstd_level > 22)
    throw std::invalid_argument("--zstd-level must be 1..22, got " + std::to_string(o.zstd_level));
  if (o.encoding == Encoding::u8)
    throw std::invalid_argument("--encoding u8 is only for flags; use f32, f16, q16 or q8");
  if (o.memory_budget < (16ull << 20)) throw std::invalid_argument("--memory-budget must be at least 16M");
  if (o.weights != "count" && o.weights != "volume")
    throw std::invalid_argument("--weights must be count or volume, got " + o.weights);
  if (qs.empty()) throw std::invalid_argument("no quantities to build");
  int max_components = 1;
  std::set<std::string> names;
  for (const auto& q : qs) {
    if (q.components != 1 && q.components != 3)
      throw std::invalid_argument("quantity " + q.name + " has " + std::to_string(q.components) +
                                  " components; only scalars and vectors are supported");
    if (q.name.empty() || q.name == kFlagsQuantity || !names.insert(q.name).second)
      throw std::invalid_argument("quantity name '" + q.name + "' is reserved, empty or repeated");
    max_components = std::max(max_components, q.components);
  }
  check_max_lod(o.max_lod, o.halo, max_components);
}

nlohmann::json build_stats(const BuildResult& r, const BuildOptions& o) {
  return {{"tool", kToolName},
          {"seconds",
           {{"read", r.seconds_read},
            {"bin", r.seconds_bin},
            {"lod", r.seconds_lod},
            {"write", r.seconds_write},
            {"geometry", r.seconds_geometry},
            {"derive", r.seconds_derive},
            {"total", r.seconds_total}}},
          {"output_bytes", r.output_bytes},
          {"reduction_percent", r.reduction_percent()},
          {"peak_rss_bytes", r.peak_rss},
          {"peak_rss_bytes_after", {{"bin", r.peak_rss_bin}, {"tiles", r.peak_rss_tiles}}},
          {"memory_budget", o.memory_budget},
          {"threads", {{"read", r.read_threads}, {"lod", r.lod_threads}}},
          {"bucket_bytes", r.bucket_bytes},
          {"cells_skipped_invalid", r.cells_skipped},
          {"cells_outside_bounds", r.cells_outside},
          // This run's times (an --append run adds to the times already there) and the wall
          // seconds each took from its read to its last tile.
          {"times", {{"built", r.times_built}, {"seconds", r.seconds_per_time}, {"kept", r.times_kept}}},
          // What --append needs to build the next times as these were (the rest is in the manifest).
          {"options",
           {{"zstd_level", o.zstd_level},
            {"centres", o.centres},
            {"bounds_given", o.bounds.has_value()},
            {"weights", o.weights},
            {"grad_scheme", o.grad_scheme ? nlohmann::json(*o.grad_scheme) : nlohmann::json(nullptr)}}}};
}


void write_geometry(const GeometrySource* geometry, const Box& area, const fs::path& scratch, const fs::path& out_dir,
                    Progress& progress, Manifest& m, BuildResult& r) {
  if (!geometry || geometry->patch_names().empty()) return;
  GlbWriter glb(scratch, geometry->patch_names(), area.centre());
  int64_t faces = 0;
  progress.begin("geometry", 0, "faces");
  geometry->for_each_face([&](size_t patch, std::span<const glm::dvec3> pts) {
    glb.add_face(patch, pts);
    if ((++faces & 0xFFFF) == 0) {
      throw_if_cancelled();
      progress.update(static_cast<uint64_t>(faces));
    }
  });
  progress.update(static_cast<uint64_t>(faces));
  progress.end();
  if (glb.triangles() > 0) {
    const GlbStats gs = glb.write(out_dir / "geometry.glb");
    m.geometry.push_back(GeometryFile{"geometry.glb", gs.bytes, gs.patches, gs.triangles, area.centre()});
    r.geometry_bytes = gs.bytes;
    r.triangles = gs.triangles;
  }
}

std::vector<Quantity> manifest_quantities(const std::vector<QuantitySpec>& qs, const BuildOptions& o) {
  std::vector<Quantity> out;
  for (const auto& q : qs) {
    Quantity mq;
    mq.name = q.name;
    mq.kind = q.components == 1 ? "scalar" : "vector";
    mq.components = q.components;
    mq.encoding = o.encoding;
    mq.shuffle = o.shuffle;
    mq.predicted = o.predict;
    mq.dimensions = q.dimensions;
    mq.units = q.units;
    out.push_back(std::move(mq));
  }
  Quantity flags;
  flags.name = kFlagsQuantity;
  flags.kind = "flags";
  flags.components = 1;
  flags.encoding = Encoding::u8;
  flags.shuffle = false;
  out.push_back(std::move(flags));
  return out;
}


void finish_manifest(Manifest& m, BuildResult& r, const BuildOptions& o, const SourceInfo& info, const RegionGrid& grid,
                     const std::vector<QuantitySpec>& qs, const SeriesStats& series,
                     const std::vector<int64_t>& nonempty_index, const fs::path& temp_dir, clock::time_point start) {
  m.source_path = info.path;
  m.source_cells = r.cells;
  m.source_decomposed = info.decomposed;
  m.grid = grid;
  m.max_lod = o.max_lod;
  m.halo = o.halo;
  m.pack_bytes = r.pack_bytes;
  m.quantities = manifest_quantities(qs, o);
  series.fill(m);
  m.index_entries = m.regions.size() * m.quantities.size() * (static_cast<uint64_t>(o.max_lod) + 1) * m.times.size();
  for (int64_t id = 0; id < grid.count(); ++id)
    if (nonempty_index[static_cast<size_t>(id)] < 0) m.empty_regions.push_back(id);

  std::error_code ec;
  const uint64_t idx_bytes = fs::file_size(temp_dir / "tiles.idx", ec);
  for (const GeometryFile& g : m.geometry) r.output_bytes += g.bytes;
  r.output_bytes += r.pack_bytes + (ec ? 0 : idx_bytes);
  r.peak_rss = peak_rss_bytes();
  r.seconds_total = since(start);
  m.build = build_stats(r, o);
}

namespace {
// Everything a time needs besides its own cells: built once, shared by the times.
struct Series {
  const RegionGrid* grid;
  const ValueLayout* layout;
  const Partitioning* partitions;
  const MemoryPlan* plan;
  const fs::path* scratch;
  TileSettings settings;
  std::vector<int64_t> nonempty_index;  // from the first time (or the extended dataset)
  int64_t nonempty = 0;
  uint64_t derive_memory = 0;  // what the source's preparation may use (the passes are idle then)
  unsigned derive_threads = 1;
};

// Pass 1 (bin), pass 2 (halo parts) and pass 3 (tiles into the pack) of one time.
void build_time(const CellSource& cells, size_t t, const std::string& name, Series& s, const BuildOptions& o,
                PackWriter& pack, SeriesStats& series, Progress& progress, BuildResult& r) {
  const auto start = clock::now();
  const auto& qs = cells.quantities();
  const size_t times = cells.time_count();
  {
    const auto t_derive = clock::now();
    bool begun = false;
    cells.prepare_time(t, s.derive_memory, s.derive_threads, *s.scratch, [&](int64_t done, int64_t total) {
      if (!begun) progress.begin("derive", static_cast<uint64_t>(total), "cells");
      begun = true;
      progress.update(static_cast<uint64_t>(done));
      throw_if_cancelled();
    }, std::nullopt);
    if (begun) progress.end();
    r.seconds_derive += since(t_derive);
  }
  BinSettings bs{o.max_lod, o.bounds.has_value(), Placing::locate, t, name};
  if (times > 1) bs.placing = t == 0 ? Placing::locate_and_record : Placing::replay;
  const BinResult bins = bin_cells(cells, *s.grid, *s.layout, *s.partitions, *s.plan, bs, *s.scratch, progress);
  r.cells_skipped += bins.cells_skipped;
  r.bucket_bytes = std::max(r.bucket_bytes, bins.bucket_bytes);
  r.seconds_read += bins.read_seconds;
  r.seconds_bin += bins.bin_seconds;
  r.peak_rss_bin = std::max(r.peak_rss_bin, peak_rss_bytes());
  if (t == 0) {
    r.cells_binned = bins.cells_binned;
    r.cells_outside = bins.cells_outside;
  }
  const std::string at = times > 1 || o.append ? "time " + name + ": " : "";
  if (!o.skip_invalid && bins.cells_skipped > 0) {
    std::string what;
    for (size_t q = 0; q < qs.size(); ++q)
      if (bins.invalid[q] > 0)
        what += (what.empty() ? "" : ", ") + std::string("field ") + qs[q].name + ": " +
                std::to_string(bins.invalid[q]) + " cells";
    throw std::runtime_error(at + "NaN or Inf values (" + what +
                             "); fix the case or pass --skip-invalid to drop those cells");
  }
  if (bins.cells_binned == 0) throw std::runtime_error(at + "no cell centre lies inside the study area");

  RegionPassContext ctx{s.grid, s.layout, s.partitions, s.plan, &bins, *s.scratch, o.max_lod, {}, 0};
  if (s.nonempty_index.empty()) {
    s.nonempty_index.assign(static_cast<size_t>(s.grid->count()), -1);
    for (int64_t id = 0; id < s.grid->count(); ++id)
      if (bins.region_cells[static_cast<size_t>(id)] > 0) s.nonempty_index[static_cast<size_t>(id)] = s.nonempty++;
  }
  // Every time has the regions of the first (the halo pass finds neighbours by their slot).
  std::vector<int64_t> ids;
  for (int64_t id = 0; id < s.grid->count(); ++id)
    if (bins.region_cells[static_cast<size_t>(id)] > 0) ids.push_back(id);
  series.check_regions(name, ids);
  ctx.nonempty_index = s.nonempty_index;
  ctx.nonempty = s.nonempty;

  std::optional<PartStore> store;
  double parts_seconds = 0;
  PyramidCache cache(o.pyramid_cache_bytes.value_or(s.plan->pyramid_cache_bytes));
  if (o.halo) {
    ctx.cache = &cache;
    store.emplace(*s.scratch / "parts.bin", o.max_lod, s.layout->slots);
    parts_seconds = publish_parts(ctx, *store, progress);
  }
  TilePassResult tiles = write_tiles(ctx, store ? &*store : nullptr, s.settings, pack, progress);
  store.reset();
  remove_buckets(*s.scratch, cells.piece_count(), *s.partitions);
  // The heap the time's passes freed stays with the allocator, fragmented: the next time's
  // passes then take more, up to a steady state. Handing it back (malloc_trim) costs its page
  // faults again at every time (docs/performance.md, "Figures behind design choices"), so it
  // is done only when the held memory is over half the budget, where that growth could pass
  // the budget.
  if (current_rss_bytes() > o.memory_budget / 2) ::malloc_trim(0);
  series.add_time(name, bins.min, bins.max, bins.invalid, std::move(tiles.regions));
  r.tiles += tiles.tiles;
  r.seconds_lod += parts_seconds + tiles.lod_seconds;
  r.seconds_write += tiles.write_seconds;
  r.peak_rss_tiles = std::max(r.peak_rss_tiles, peak_rss_bytes());
  r.times_built.push_back(name);
  r.seconds_per_time.push_back(since(start));
}

BuildResult build(const CellSource& cells, const GeometrySource* geometry, const SourceInfo& info,
                  const BuildOptions& o) {
  const auto start = clock::now();
  const auto& qs = cells.quantities();
  check_options(o, qs);
  if (info.times.size() != cells.time_count())
    throw std::invalid_argument("the source holds " + std::to_string(cells.time_count()) + " times, named " +
                                std::to_string(info.times.size()));
  const Manifest* base = o.append ? &*o.append : nullptr;
  if (base) check_append_base(*base, cells, o);
  const RegionGrid grid =
      base ? base->grid : RegionGrid::make(o.bounds ? *o.bounds : info.point_bounds, o.region_size);
  const Box area = grid.bounds;
  std::vector<int> comps;
  for (const auto& q : qs) comps.push_back(q.components);
  if (o.weights == "volume" && !cells.weights())
    throw std::invalid_argument("--weights volume: the source gives no cell volumes (they come with --centres openfoam)");
  const ValueLayout layout(comps, o.weights == "volume");
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const MemoryPlan plan =
      plan_memory(o.memory_budget, threads, cells.piece_count(), grid.count(), o.max_lod, layout.record_slots(), o.halo,
                  cells.computes());
  const Partitioning partitions{grid.count(), plan.regions_per_partition};

  BuildResult r;
  r.regions = grid.count();
  r.read_threads = plan.read_threads;
  r.lod_threads = plan.lod_threads;
  r.regions_per_partition = plan.regions_per_partition;
  r.input_bytes = info.input_bytes;
  r.cells = cells.cell_count();

  DatasetWriter dataset(o.out, o.force || base);
  r.out = dataset.out();
  fs::path scratch_path = o.temp_dir.empty() ? dataset.temp_dir() / ".scratch"
                                             : o.temp_dir / ("cfdtiles-build-" + std::to_string(::getpid()));
  ScratchDir scratch(scratch_path);
  Progress progress(o.progress);

  // An extended dataset's frames and entries come first, as they are.
  std::optional<PackWriter> pack;
  if (base) {
    take_over_dataset(dataset.out(), *base, dataset.temp_dir(), progress);
    pack.emplace(dataset.temp_dir(), PackWriter::Continue{base->pack_bytes});
    keep_entries(dataset.out(), *base, *pack);
    r.times_kept = base->times.size();
  } else {
    pack.emplace(dataset.temp_dir(), PackWriter::Order::ascending);
  }
  SeriesStats series = base ? SeriesStats(*base) : SeriesStats(qs.size());

  Series s{&grid, &layout, &partitions, &plan, &scratch.path(), {}, {}, 0, o.memory_budget / 2,
           static_cast<unsigned>(threads)};
  for (const auto& q : qs) s.settings.names.push_back(q.name);
  s.settings.encoding = o.encoding;
  s.settings.shuffle = o.shuffle;
  s.settings.predict = o.predict;
  s.settings.predict_every = o.predict_every;
  s.settings.zstd_level = o.zstd_level;
  s.settings.halo = o.halo;
  if (base) {
    s.nonempty_index.assign(static_cast<size_t>(grid.count()), -1);
    for (const Region& reg : base->regions) s.nonempty_index[static_cast<size_t>(reg.id)] = s.nonempty++;
  }
  for (size_t t = 0; t < cells.time_count(); ++t) {
    const size_t index = r.times_kept + t;
    s.settings.time = static_cast<uint32_t>(index);
    if (cells.time_count() > 1 || base)
      progress.set_prefix("time " + info.times[t] + " (" + std::to_string(t + 1) + "/" +
                          std::to_string(cells.time_count()) + ") ");
    build_time(cells, t, info.times[t], s, o, *pack, series, progress, r);
  }
  progress.set_prefix("");
  r.regions_nonempty = s.nonempty;
  r.pack_bytes = pack->finish();
  pack.reset();

  Manifest m;
  const auto t_geo = clock::now();
  if (base)
    m.geometry = base->geometry;  // linked by copy_dataset_files
  else
    write_geometry(geometry, area, scratch.path(), dataset.temp_dir(), progress, m, r);
  r.seconds_geometry = since(t_geo);
  scratch.remove();
  throw_if_cancelled();

  m.input_bytes = extended_input_bytes(base, info);
  r.input_bytes = m.input_bytes;  // the reduction is the whole dataset's
  finish_manifest(m, r, o, info, grid, qs, series, s.nonempty_index, dataset.temp_dir(), start);
  dataset.write_file("manifest.json", to_json(m).dump(1) + "\n");
  dataset.commit();
  return r;
}

}  // namespace

BuildResult run_build(const CellSource& cells, const GeometrySource* geometry, const SourceInfo& info,
                      const BuildOptions& options) {
  try {
    return build(cells, geometry, info, options);
  } catch (const Cancelled&) {
    BuildResult r;
    r.cancelled = true;
    return r;
  }
}

}  // namespace cfdtiles::build
