#include "cfdtiles/isosurface/extract.hpp"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <mutex>
#include <optional>

#include "cfdtiles/isosurface/sample_block.hpp"
#include "cfdtiles/isosurface/tile_store.hpp"
#include "cfdtiles/work_team.hpp"

namespace cfdtiles::iso {
namespace {

// The range of the quantity's values (vectors: magnitudes) over a region's voxels at `lod`,
// over all times.
std::pair<double, double> region_range(const Manifest& m, const Region& region, int quantity, int lod) {
  const RegionTiles& t = region.tiles[static_cast<size_t>(quantity)];
  const auto& lo = t.min[static_cast<size_t>(lod)];
  const auto& hi = t.max[static_cast<size_t>(lod)];
  const size_t k = m.quantities[static_cast<size_t>(quantity)].components > 1 ? 3 : 0;
  return {lo[k], hi[k]};
}

// The lattice of global samples at the request's LoD, and its cube range inside the bounds.
Lattice make_lattice(const Manifest& m, const ResolvedIso& r) {
  Lattice l;
  const int64_t n = int64_t{1} << r.lod;
  const Box& b = m.grid.bounds;
  const glm::dvec3 origin = b.centre();
  double reach = 0, finest = HUGE_VAL;
  for (int d = 0; d < 3; ++d) {
    l.samples[d] = m.grid.dims[d] * n;
    l.spacing[d] = (b.max[d] - b.min[d]) / static_cast<double>(l.samples[d]);
    l.first[d] = b.min[d] + 0.5 * l.spacing[d] - origin[d];
    l.lo[d] = 0;
    l.hi[d] = l.spacing[d] > 0 ? l.samples[d] - 1 : 0;  // a flat axis (2D case) has no cubes
    if (r.request.bounds && l.spacing[d] > 0) {
      // Samples whose centre lies in the closed box, and the cubes between them.
      const double h = l.spacing[d];
      const double first = std::ceil((r.request.bounds->min[d] - b.min[d]) / h - 0.5);
      const double last = std::floor((r.request.bounds->max[d] - b.min[d]) / h - 0.5);
      l.lo[d] = static_cast<int64_t>(std::clamp(first, 0.0, static_cast<double>(l.samples[d])));
      l.hi[d] = static_cast<int64_t>(std::clamp(last, -1.0, static_cast<double>(l.samples[d] - 1)));
    }
    reach = std::max(reach, 0.5 * (b.max[d] - b.min[d]));
    if (l.spacing[d] > 0) finest = std::min(finest, l.spacing[d]);
  }
  l.value = r.request.value;
  // A vertex this close to a sample goes on it: 8 float32 ulps at the farthest position, so
  // any two vertices that stay apart differ in float32 (a zero-length axis has spacing 0 and
  // no cubes).
  l.snap = std::clamp(8 * reach * 0x1p-23 / (finest == HUGE_VAL ? 1.0 : finest), 1e-6, 0.05);
  return l;
}

// Whether the cubes of `region` can cross the value: its own range and those of the
// neighbours above it, whose first voxels its last cubes reach, straddle it; and the bounds
// leave it some cubes.
bool may_cross(const Manifest& m, const ResolvedIso& r, const Lattice& l, const Region& region) {
  const int64_t n = int64_t{1} << r.lod;
  for (int d = 0; d < 3; ++d) {
    const int64_t base = region.index[static_cast<size_t>(d)] * n;
    if (std::max<int64_t>(base, l.lo[d]) >= std::min<int64_t>(base + n, l.hi[d])) return false;
  }
  double lo = HUGE_VAL, hi = -HUGE_VAL;
  for (int c = 0; c < 8; ++c) {
    std::array<int64_t, 3> j = region.index;
    bool inside = true;
    for (int d = 0; d < 3; ++d) {
      j[static_cast<size_t>(d)] += (c >> d) & 1;
      inside = inside && j[static_cast<size_t>(d)] < m.grid.dims[static_cast<size_t>(d)];
    }
    const Region* owner = inside ? m.region(m.grid.id(j[0], j[1], j[2])) : nullptr;
    if (!owner) continue;
    const auto [a, b] = region_range(m, *owner, r.quantity, r.lod);
    lo = std::min(lo, a);
    hi = std::max(hi, b);
  }
  return lo < r.request.value && hi >= r.request.value;
}

int outer_axis(const RegionGrid& g) {
  int a = 0;
  for (int d = 1; d < 3; ++d)
    if (g.dims[static_cast<size_t>(d)] > g.dims[static_cast<size_t>(a)]) a = d;
  return a;
}

}  // namespace

uint64_t estimate_triangles(const Manifest& m, const ResolvedIso& r) {
  const Lattice l = make_lattice(m, r);
  const uint64_t n = uint64_t{1} << r.lod;
  uint64_t regions = 0;
  for (const Region& region : m.regions) regions += may_cross(m, r, l, region) ? 1 : 0;
  return regions * 2 * n * n;
}

ExtractResult extract(const Manifest& m, const PackReader& pack, const ResolvedIso& r, const ExtractOptions& options) {
  ExtractResult result;
  result.origin = m.grid.bounds.centre();
  const Lattice lattice = make_lattice(m, r);
  const int64_t n = int64_t{1} << r.lod;
  const int axis = outer_axis(m.grid);
  const auto layer_of = [&](int64_t region) { return m.grid.index(region)[static_cast<size_t>(axis)]; };

  std::vector<std::vector<const Region*>> layers(static_cast<size_t>(m.grid.dims[static_cast<size_t>(axis)]));
  for (const Region& region : m.regions)
    if (may_cross(m, r, lattice, region)) layers[static_cast<size_t>(region.index[static_cast<size_t>(axis)])].push_back(&region);

  TileStore values(m, pack, r.quantity, r.lod, r.time);
  std::optional<TileStore> colors;
  if (r.color >= 0) colors.emplace(m, pack, r.color, r.lod, r.time);
  MeshMerger merger(r.color >= 0);
  std::atomic<uint64_t> triangles{0};
  std::atomic<bool> stop{false};
  std::mutex error_mu;
  auto fail = [&](ExtractStatus status, const std::string& why) {
    std::lock_guard lock(error_mu);
    if (result.status == ExtractStatus::ok) {
      result.status = status;
      result.error = why;
    }
    stop = true;
  };
  auto cancelled = [&] { return stop.load() || (options.cancel && options.cancel->load()); };

  std::vector<RegionMesh> meshes;  // of one layer, merged in order
  WorkTeam team(static_cast<unsigned>(std::max(1, options.threads)));
  std::vector<SampleBlock> blocks(2 * team.threads());  // values and colours, per thread
  for (size_t o = 0; o < layers.size() && !cancelled(); ++o) {
    const auto& layer = layers[o];
    if (layer.empty()) continue;
    // Tiles of layers below o - 1 are no longer reached.
    const auto old = [&](int64_t region) { return layer_of(region) + 1 < static_cast<int64_t>(o); };
    values.drop_if(old);
    if (colors) colors->drop_if(old);
    for (const Region* region : layer)
      for (int64_t id : block_regions(m, region->id)) {
        values.want(id);
        if (colors) colors->want(id);
      }
    std::vector<std::pair<TileStore*, int64_t>> todo;
    for (int64_t id : values.unfilled()) todo.emplace_back(&values, id);
    if (colors)
      for (int64_t id : colors->unfilled()) todo.emplace_back(&*colors, id);
    std::sort(todo.begin(), todo.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
    team.for_each(todo.size(), [&](size_t i, size_t) {
      std::string why;
      if (!cancelled() && !todo[i].first->fill(todo[i].second, why)) fail(ExtractStatus::damaged, why);
    });
    result.tiles_decoded += static_cast<int64_t>(todo.size());
    result.peak_tile_bytes = std::max(result.peak_tile_bytes, values.bytes() + (colors ? colors->bytes() : 0));
    if (cancelled()) break;

    meshes.resize(std::max(meshes.size(), layer.size()));
    team.for_each(layer.size(), [&](size_t i, size_t w) {
      if (cancelled()) return;
      SampleBlock& block = blocks[2 * w];
      SampleBlock& color_block = blocks[2 * w + 1];
      const Region& region = *layer[i];
      gather_block(m, values, r.lod, region.id, block);
      if (colors) gather_block(m, *colors, r.lod, region.id, color_block);
      const std::array<int64_t, 3> base = {region.index[0] * n, region.index[1] * n, region.index[2] * n};
      mesh_region(lattice, base, block, colors ? &color_block : nullptr, meshes[i]);
      if (triangles.fetch_add(meshes[i].triangle_count()) + meshes[i].triangle_count() > options.max_triangles)
        fail(ExtractStatus::too_many_triangles, "");
    });
    if (cancelled()) break;
    for (size_t i = 0; i < layer.size(); ++i) merger.add(meshes[i]);
    result.regions_meshed += static_cast<int64_t>(layer.size());
  }
  if (result.status == ExtractStatus::ok && options.cancel && options.cancel->load())
    result.status = ExtractStatus::cancelled;
  result.triangles_at_least = std::max<uint64_t>(triangles.load(), merger.triangle_count());
  if (result.status != ExtractStatus::ok) return result;
  result.mesh = merger.finish();
  if (!result.mesh.colors.empty()) {
    const auto [lo, hi] = std::minmax_element(result.mesh.colors.begin(), result.mesh.colors.end());
    result.color_min = *lo;
    result.color_max = *hi;
  }
  return result;
}

}  // namespace cfdtiles::iso
