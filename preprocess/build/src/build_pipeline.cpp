#include "cfdtiles/build/build_pipeline.hpp"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <optional>
#include <set>
#include <stdexcept>
#include <thread>

#include "cfdtiles/build/bin_pass.hpp"
#include "cfdtiles/build/cancel.hpp"
#include "cfdtiles/build/dataset_writer.hpp"
#include "cfdtiles/build/glb_writer.hpp"
#include "cfdtiles/build/region_pass.hpp"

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

void check_options(const BuildOptions& o, const std::vector<QuantitySpec>& qs) {
  if (o.halo != 0 && o.halo != 1) throw std::invalid_argument("--halo must be 0 or 1, got " + std::to_string(o.halo));
  if (o.zstd_level < 1 || o.zstd_level > 22)
    throw std::invalid_argument("--zstd-level must be 1..22, got " + std::to_string(o.zstd_level));
  if (o.encoding == Encoding::u8)
    throw std::invalid_argument("--encoding u8 is only for flags; use f32, f16, q16 or q8");
  if (o.memory_budget < (16ull << 20)) throw std::invalid_argument("--memory-budget must be at least 16M");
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
            {"total", r.seconds_total}}},
          {"output_bytes", r.output_bytes},
          {"reduction_percent", r.reduction_percent()},
          {"peak_rss_bytes", r.peak_rss},
          {"peak_rss_bytes_after", {{"bin", r.peak_rss_bin}, {"tiles", r.peak_rss_tiles}}},
          {"memory_budget", o.memory_budget},
          {"threads", {{"read", r.read_threads}, {"lod", r.lod_threads}}},
          {"bucket_bytes", r.bucket_bytes},
          {"cells_skipped_invalid", r.cells_skipped},
          {"cells_outside_bounds", r.cells_outside}};
}

BuildResult build(const CellSource& cells, const GeometrySource* geometry, const SourceInfo& info,
                  const BuildOptions& o) {
  const auto start = clock::now();
  const auto& qs = cells.quantities();
  check_options(o, qs);
  const Box area = o.bounds ? *o.bounds : info.point_bounds;
  const RegionGrid grid = RegionGrid::make(area, o.region_size);
  std::vector<int> comps;
  for (const auto& q : qs) comps.push_back(q.components);
  const ValueLayout layout(comps);
  const int threads = o.threads > 0 ? o.threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const MemoryPlan plan =
      plan_memory(o.memory_budget, threads, cells.piece_count(), grid.count(), o.max_lod, layout.slots, o.halo);
  const Partitioning parts{grid.count(), plan.regions_per_part};

  BuildResult r;
  r.regions = grid.count();
  r.read_threads = plan.read_threads;
  r.lod_threads = plan.lod_threads;
  r.regions_per_part = plan.regions_per_part;
  r.input_bytes = info.input_bytes;
  r.cells = cells.cell_count();

  DatasetWriter dataset(o.out, o.force);
  r.out = dataset.out();
  fs::path scratch_path = o.temp_dir.empty() ? dataset.temp_dir() / ".scratch"
                                             : o.temp_dir / ("cfdtiles-build-" + std::to_string(::getpid()));
  ScratchDir scratch(scratch_path);
  Progress progress(o.progress);

  // Pass 1.
  const BinResult bins =
      bin_cells(cells, grid, layout, parts, plan, {o.max_lod, o.bounds.has_value()}, scratch.path(), progress);
  r.cells_binned = bins.cells_binned;
  r.cells_skipped = bins.cells_skipped;
  r.cells_outside = bins.cells_outside;
  r.bucket_bytes = bins.bucket_bytes;
  r.seconds_read = bins.read_seconds;
  r.seconds_bin = bins.bin_seconds;
  r.peak_rss_bin = peak_rss_bytes();
  if (!o.skip_invalid && bins.cells_skipped > 0) {
    std::string what;
    for (size_t q = 0; q < qs.size(); ++q)
      if (bins.invalid[q] > 0)
        what += (what.empty() ? "" : ", ") + std::string("field ") + qs[q].name + ": " +
                std::to_string(bins.invalid[q]) + " cells";
    throw std::runtime_error("NaN or Inf values (" + what +
                             "); fix the case or pass --skip-invalid to drop those cells");
  }
  if (bins.cells_binned == 0) throw std::runtime_error("no cell centre lies inside the study area");

  RegionPassContext ctx{&grid, &layout, &parts, &plan, &bins, scratch.path(), o.max_lod, {}, 0};
  ctx.slot_of.assign(static_cast<size_t>(grid.count()), -1);
  for (int64_t id = 0; id < grid.count(); ++id)
    if (bins.region_cells[static_cast<size_t>(id)] > 0) ctx.slot_of[static_cast<size_t>(id)] = ctx.nonempty++;
  r.regions_nonempty = ctx.nonempty;

  // Pass 2: halo parts; pass 3: tiles.
  std::optional<PartStore> store;
  double parts_seconds = 0;
  PyramidCache cache(o.pyramid_cache_bytes.value_or(plan.pyramid_cache_bytes));
  if (o.halo) {
    ctx.cache = &cache;
    store.emplace(scratch.path() / "parts.bin", o.max_lod, layout.slots);
    parts_seconds = publish_parts(ctx, *store, progress);
  }
  TileSettings settings;
  for (const auto& q : qs) settings.names.push_back(q.name);
  settings.encoding = o.encoding;
  settings.shuffle = o.shuffle;
  settings.zstd_level = o.zstd_level;
  settings.halo = o.halo;
  PackWriter pack(dataset.temp_dir());
  TilePassResult tiles = write_tiles(ctx, store ? &*store : nullptr, settings, pack, progress);
  r.pack_bytes = pack.finish();
  r.tiles = tiles.tiles;
  r.seconds_lod = parts_seconds + tiles.lod_seconds;
  r.seconds_write = tiles.write_seconds;
  store.reset();
  r.peak_rss_tiles = peak_rss_bytes();

  Manifest m;
  // Geometry: wall patches.
  const auto t_geo = clock::now();
  if (geometry && !geometry->patch_names().empty()) {
    GlbWriter glb(scratch.path(), geometry->patch_names(), area.centre());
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
      const GlbStats gs = glb.write(dataset.temp_dir() / "geometry.glb");
      m.geometry.push_back(GeometryFile{"geometry.glb", gs.bytes, gs.patches, gs.triangles, area.centre()});
      r.geometry_bytes = gs.bytes;
      r.triangles = gs.triangles;
    }
  }
  r.seconds_geometry = since(t_geo);
  scratch.remove();
  throw_if_cancelled();

  // Manifest.
  m.source_path = info.path;
  m.source_time = info.time;
  m.source_cells = r.cells;
  m.source_decomposed = info.decomposed;
  m.input_bytes = info.input_bytes;
  m.grid = grid;
  m.max_lod = o.max_lod;
  m.halo = o.halo;
  m.times = {info.time};
  m.pack_bytes = r.pack_bytes;
  m.index_entries = r.tiles;
  for (size_t q = 0; q < qs.size(); ++q) {
    Quantity mq;
    mq.name = qs[q].name;
    mq.kind = qs[q].components == 1 ? "scalar" : "vector";
    mq.components = qs[q].components;
    mq.encoding = o.encoding;
    mq.shuffle = o.shuffle;
    mq.dimensions = qs[q].dimensions;
    mq.units = qs[q].units;
    mq.min = bins.min[q];
    mq.max = bins.max[q];
    mq.invalid_cells = bins.invalid[q];
    m.quantities.push_back(std::move(mq));
  }
  Quantity flags;
  flags.name = kFlagsQuantity;
  flags.kind = "flags";
  flags.components = 1;
  flags.encoding = Encoding::u8;
  flags.shuffle = false;
  m.quantities.push_back(std::move(flags));
  m.regions = std::move(tiles.regions);
  for (int64_t id = 0; id < grid.count(); ++id)
    if (ctx.slot_of[static_cast<size_t>(id)] < 0) m.empty_regions.push_back(id);

  std::error_code ec;
  const uint64_t idx_bytes = fs::file_size(dataset.temp_dir() / "tiles.idx", ec);
  r.output_bytes = r.pack_bytes + (ec ? 0 : idx_bytes) + r.geometry_bytes;
  r.peak_rss = peak_rss_bytes();
  r.seconds_total = since(start);
  m.build = build_stats(r, o);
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
