// manifest.json writer and the Manifest lookups (schema: docs/dataset-format.md). The
// validating reader is in manifest_read.cpp.
#include "cfdtiles/manifest.hpp"

#include <algorithm>

#include "cfdtiles/pack.hpp"

namespace cfdtiles {
namespace {

using nlohmann::json;

json vec3(const glm::dvec3& v) { return json::array({v.x, v.y, v.z}); }
json box_json(const Box& b) { return {{"min", vec3(b.min)}, {"max", vec3(b.max)}}; }

// Scalars store one number, vectors [x, y, z, magnitude].
json stat_json(const Quantity& q, const std::vector<double>& v) {
  if (q.kind == "scalar" && v.size() == 1) return v[0];
  return v;
}

json quantity_json(const Quantity& q) {
  json j = {{"name", q.name},
            {"kind", q.kind},
            {"components", q.components},
            {"encoding", std::string(encoding_name(q.encoding))},
            {"shuffle", q.shuffle}};
  if (q.kind == "flags") return j;
  j["predicted"] = q.predicted;
  j["dimensions"] = q.dimensions;
  j["units"] = q.units;
  j["min"] = stat_json(q, q.min);
  j["max"] = stat_json(q, q.max);
  j["invalid_cells"] = q.invalid_cells;
  if (q.time_ranges.empty()) return j;  // a single-time dataset may leave it out: its range is the quantity's
  json ranges = json::array();
  for (const TimeRange& t : q.time_ranges)
    ranges.push_back({{"min", stat_json(q, t.min)}, {"max", stat_json(q, t.max)}, {"invalid_cells", t.invalid_cells}});
  j["time_ranges"] = std::move(ranges);
  return j;
}

json tiles_json(const Quantity& q, const RegionTiles& t) {
  json j = {{"bytes", t.bytes}};
  if (q.kind == "flags") {
    j["inferred"] = t.inferred;
    return j;
  }
  json mins = json::array(), maxs = json::array();
  for (const auto& v : t.min) mins.push_back(stat_json(q, v));
  for (const auto& v : t.max) maxs.push_back(stat_json(q, v));
  j["min"] = std::move(mins);
  j["max"] = std::move(maxs);
  return j;
}

}  // namespace

int Manifest::quantity_index(const std::string& name) const {
  for (size_t i = 0; i < quantities.size(); ++i)
    if (quantities[i].name == name) return static_cast<int>(i);
  return -1;
}

int64_t Manifest::time_index(std::string_view name) const {
  for (size_t i = 0; i < times.size(); ++i)
    if (times[i] == name) return static_cast<int64_t>(i);
  return -1;
}

const Region* Manifest::region(int64_t id) const {
  auto it = std::lower_bound(regions.begin(), regions.end(), id, [](const Region& r, int64_t v) { return r.id < v; });
  return it != regions.end() && it->id == id ? &*it : nullptr;
}

json to_json(const Manifest& m) {
  json j;
  j["format"] = "cfdtiles-dataset";
  j["version"] = kManifestVersion;
  j["source"] = {{"path", m.source_path},
                 {"time", m.source_time},
                 {"cells", m.source_cells},
                 {"decomposed", m.source_decomposed},
                 {"input_bytes", m.input_bytes}};
  j["bounds"] = box_json(m.grid.bounds);
  j["origin"] = vec3(m.grid.bounds.centre());
  j["grid"] = {{"requested_size", m.grid.requested_size}, {"dims", m.grid.dims}, {"region_size", vec3(m.grid.size)}};
  j["max_lod"] = m.max_lod;
  j["halo"] = m.halo;
  j["voxel_order"] = "x-fastest";
  j["times"] = m.times;
  j["pack"] = {{"file", "tiles.pack"}, {"bytes", m.pack_bytes}};
  j["index"] = {{"file", "tiles.idx"}, {"entries", m.index_entries}, {"entry_bytes", sizeof(IndexEntry)}};
  json qs = json::array();
  for (const auto& q : m.quantities) qs.push_back(quantity_json(q));
  j["quantities"] = std::move(qs);
  json regions = json::array();
  for (const auto& r : m.regions) {
    json tiles = json::object();
    for (size_t q = 0; q < m.quantities.size() && q < r.tiles.size(); ++q)
      tiles[m.quantities[q].name] = tiles_json(m.quantities[q], r.tiles[q]);
    regions.push_back({{"id", r.id},
                       {"index", r.index},
                       {"bounds", box_json(r.bounds)},
                       {"cells", r.cells},
                       {"tiles", std::move(tiles)}});
  }
  j["regions"] = std::move(regions);
  j["empty_regions"] = m.empty_regions;
  json geometry = json::array();
  for (const auto& g : m.geometry)
    geometry.push_back({{"file", g.file},
                        {"bytes", g.bytes},
                        {"patches", g.patches},
                        {"triangles", g.triangles},
                        {"origin", vec3(g.origin)}});
  j["geometry"] = std::move(geometry);
  j["build"] = m.build.is_null() ? json::object() : m.build;
  return j;
}

}  // namespace cfdtiles
