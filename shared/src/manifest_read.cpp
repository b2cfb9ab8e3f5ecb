// Validating manifest reader. Every check reports the first problem as
// "<property path>: <what is wrong>" (e.g. "regions[3].tiles.p.bytes: expected 6 entries
// (max_lod+1), got 5"), so a hand-edited or truncated manifest is easy to fix. Nothing here
// throws: nlohmann accessors are only used after the type has been checked.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "cfdtiles/manifest.hpp"
#include "cfdtiles/pack.hpp"
#include "json_checker.hpp"

namespace cfdtiles {
namespace {

using nlohmann::json;
using namespace manifest_json;

// Helpers that fetch a member and convert it in one step.
#define CFD_MEMBER(var, obj, path, key)       \
  const json* var = c.member(obj, path, key); \
  if (!var) return false

bool read_source(Checker& c, const json& root, Manifest& m) {
  const auto source = c.members_of(root, "", "source", "path", "time", "cells", "decomposed", "input_bytes");
  if (!source) return false;
  const auto [path, time, cells, dec, input] = *source;
  return c.string(*path, "source.path", m.source_path) && c.string(*time, "source.time", m.source_time) &&
         c.integer(*cells, "source.cells", m.source_cells) &&
         c.boolean(*dec, "source.decomposed", m.source_decomposed) &&
         c.unsigned_int(*input, "source.input_bytes", m.input_bytes);
}

bool read_grid(Checker& c, const json& root, Manifest& m) {
  CFD_MEMBER(bounds, root, "", "bounds");
  Box b;
  if (!c.box(*bounds, "bounds", b)) return false;
  CFD_MEMBER(origin, root, "", "origin");
  glm::dvec3 o;
  if (!c.vec3(*origin, "origin", o)) return false;
  for (int d = 0; d < 3; ++d)
    if (!nearly_equal(o[d], b.centre()[d]))
      return c.fail("origin", "is not the centre of bounds " + vec_text(b.centre()));
  const auto grid = c.members_of(root, "", "grid", "requested_size", "dims", "region_size");
  if (!grid) return false;
  const auto [req, dims, size] = *grid;
  double m_req = 0;
  if (!c.number(*req, "grid.requested_size", m_req)) return false;
  try {
    m.grid = RegionGrid::make(b, m_req);
  } catch (const std::invalid_argument& e) {
    return c.fail("grid.requested_size", e.what());
  }
  if (!c.array(*dims, "grid.dims", 3)) return false;
  for (size_t d = 0; d < 3; ++d) {
    int64_t n = 0;
    if (!c.integer((*dims)[d], at("grid.dims", d), n, 1)) return false;
    if (n != m.grid.dims[d])
      return c.fail(at("grid.dims", d), std::to_string(n) + " does not match bounds and requested_size, which give " +
                                            std::to_string(m.grid.dims[d]));
  }
  glm::dvec3 sz;
  if (!c.vec3(*size, "grid.region_size", sz)) return false;
  for (int d = 0; d < 3; ++d)
    if (!nearly_equal(sz[d], m.grid.size[d]))
      return c.fail(at("grid.region_size", d), "does not match bounds / dims = " + vec_text(m.grid.size));

  int64_t v = 0;
  CFD_MEMBER(max_lod, root, "", "max_lod");
  if (!c.integer(*max_lod, "max_lod", v, 0, kMaxLod)) return false;
  m.max_lod = static_cast<int>(v);
  CFD_MEMBER(halo, root, "", "halo");
  if (!c.integer(*halo, "halo", v, 0, 1)) return false;
  m.halo = static_cast<int>(v);
  CFD_MEMBER(order, root, "", "voxel_order");
  std::string s;
  if (!c.string(*order, "voxel_order", s)) return false;
  if (s != "x-fastest") return c.fail("voxel_order", "\"" + s + "\" is not supported (only \"x-fastest\")");
  return true;
}

bool read_files(Checker& c, const json& root, Manifest& m) {
  CFD_MEMBER(times, root, "", "times");
  if (!c.array(*times, "times")) return false;
  if (times->empty()) return c.fail("times", "expected at least one time");
  m.times.resize(times->size());
  double previous = 0;
  for (size_t i = 0; i < times->size(); ++i) {
    const std::string path = at("times", i);
    if (!c.string((*times)[i], path, m.times[i])) return false;
    // OpenFOAM's time folder names, in numeric order: a name is a lookup key (?time=NAME),
    // so it is unique, and its number orders the series.
    const std::string& name = m.times[i];
    double value = 0;
    const auto [end, ec] = std::from_chars(name.data(), name.data() + name.size(), value);
    if (name.empty() || ec != std::errc() || end != name.data() + name.size() || !std::isfinite(value))
      return c.fail(path, "\"" + name + "\" is not a time folder name (a number such as 0.5 or 1e-05)");
    if (i > 0 && !(value > previous))
      return c.fail(path, "\"" + name + "\" does not come after \"" + m.times[i - 1] + "\" (numeric order, no repeats)");
    previous = value;
  }
  std::string name;
  const auto pack = c.members_of(root, "", "pack", "file", "bytes");
  if (!pack) return false;
  const auto [pack_file, pack_bytes] = *pack;
  if (!c.file_name(*pack_file, "pack.file", name) || !c.unsigned_int(*pack_bytes, "pack.bytes", m.pack_bytes))
    return false;
  if (m.pack_bytes < sizeof(PackHeader)) return c.fail("pack.bytes", "smaller than the 64-byte pack header");
  const auto index = c.members_of(root, "", "index", "file", "entries", "entry_bytes");
  if (!index) return false;
  const auto [index_file, entries, entry_bytes] = *index;
  uint64_t eb = 0;
  if (!c.file_name(*index_file, "index.file", name) || !c.unsigned_int(*entries, "index.entries", m.index_entries) ||
      !c.unsigned_int(*entry_bytes, "index.entry_bytes", eb))
    return false;
  if (eb != sizeof(IndexEntry)) return c.fail("index.entry_bytes", std::to_string(eb) + ", expected 64");
  return true;
}

// Scalar statistics are one number, vector ones [x, y, z, magnitude].
bool read_stat(Checker& c, const json& j, const std::string& path, const Quantity& q, std::vector<double>& out) {
  if (q.kind == "scalar") {
    out.resize(1);
    return c.number(j, path, out[0]);
  }
  return c.numbers(j, path, out, 4);
}

bool ordered(Checker& c, const std::vector<double>& min, const std::vector<double>& max, const std::string& path) {
  for (size_t i = 0; i < min.size() && i < max.size(); ++i)
    if (min[i] > max[i]) return c.fail(path, "min is greater than max");
  return true;
}

// One range per time, whose union is the quantity's min/max. Optional with one time (datasets
// written before time series: the range is then the quantity's own), required with several.
bool read_time_ranges(Checker& c, const json& j, const std::string& path, size_t times, Quantity& q) {
  const std::string rpath = join(path, "time_ranges");
  const json* ranges = c.member(j, path, "time_ranges", false);
  if (!ranges) {
    if (times > 1) return c.fail(rpath, "missing (required when the dataset has several times)");
    q.time_ranges = {TimeRange{q.min, q.max, q.invalid_cells}};
    return true;
  }
  if (!c.array(*ranges, rpath, times, " (one per time)")) return false;
  q.time_ranges.resize(times);
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> lo(q.min.size(), inf), hi(q.max.size(), -inf);  // the union, built up
  int64_t invalid = 0;
  for (size_t t = 0; t < times; ++t) {
    const std::string tpath = at(rpath, t);
    const json& r = (*ranges)[t];
    TimeRange& out = q.time_ranges[t];
    const auto range = c.members(r, tpath, "min", "max", "invalid_cells");
    if (!range) return false;
    const auto [mn, mx, inv] = *range;
    if (!read_stat(c, *mn, join(tpath, "min"), q, out.min) || !read_stat(c, *mx, join(tpath, "max"), q, out.max) ||
        !ordered(c, out.min, out.max, join(tpath, "min")) ||
        !c.integer(*inv, join(tpath, "invalid_cells"), out.invalid_cells))
      return false;
    for (size_t k = 0; k < lo.size(); ++k) {
      lo[k] = std::min(lo[k], out.min[k]);
      hi[k] = std::max(hi[k], out.max[k]);
    }
    invalid += out.invalid_cells;
  }
  if (lo != q.min) return c.fail(join(path, "min"), "is not the least of time_ranges[].min");
  if (hi != q.max) return c.fail(join(path, "max"), "is not the greatest of time_ranges[].max");
  if (invalid != q.invalid_cells) return c.fail(join(path, "invalid_cells"), "is not the sum of time_ranges[].invalid_cells");
  return true;
}

bool read_quantity(Checker& c, const json& j, const std::string& path, size_t times, Quantity& q) {
  const auto head = c.members(j, path, "name", "kind", "components", "encoding", "shuffle");
  if (!head) return false;
  const auto [name, kind, comp, enc, shuffle] = *head;
  int64_t components = 0;
  std::string enc_name;
  if (!c.string(*name, join(path, "name"), q.name) || !c.string(*kind, join(path, "kind"), q.kind) ||
      !c.integer(*comp, join(path, "components"), components, 1, 3) ||
      !c.string(*enc, join(path, "encoding"), enc_name) || !c.boolean(*shuffle, join(path, "shuffle"), q.shuffle))
    return false;
  if (q.name.empty()) return c.fail(join(path, "name"), "empty");
  q.components = static_cast<int>(components);
  const auto e = parse_encoding(enc_name);
  if (!e) return c.fail(join(path, "encoding"), "unknown encoding \"" + enc_name + "\" (f32, f16, q16, q8, u8)");
  q.encoding = *e;
  if (q.kind == "flags") {
    if (q.name != kFlagsQuantity) return c.fail(join(path, "name"), "a flags quantity must be named _flags");
    if (q.encoding != Encoding::u8) return c.fail(join(path, "encoding"), "_flags is always u8");
    if (q.components != 1) return c.fail(join(path, "components"), "_flags has 1 component");
    return true;
  }
  if (q.kind != "scalar" && q.kind != "vector")
    return c.fail(join(path, "kind"), "\"" + q.kind + "\" is not scalar, vector or flags");
  if (q.name == kFlagsQuantity) return c.fail(join(path, "name"), "_flags is reserved for the flags quantity");
  const int want = q.kind == "scalar" ? 1 : 3;
  if (q.components != want)
    return c.fail(join(path, "components"), "a " + q.kind + " has " + std::to_string(want) + " components");
  if (q.encoding == Encoding::u8) return c.fail(join(path, "encoding"), "u8 is for _flags only");
  if (const auto it = j.find("predicted"); it != j.end() && !c.boolean(*it, join(path, "predicted"), q.predicted))
    return false;
  const auto stats = c.members(j, path, "dimensions", "units", "min", "max", "invalid_cells");
  if (!stats) return false;
  const auto [dims, units, mn, mx, invalid] = *stats;
  return c.numbers(*dims, join(path, "dimensions"), q.dimensions, 7) &&
         c.string(*units, join(path, "units"), q.units) && read_stat(c, *mn, join(path, "min"), q, q.min) &&
         read_stat(c, *mx, join(path, "max"), q, q.max) &&
         c.integer(*invalid, join(path, "invalid_cells"), q.invalid_cells) &&
         ordered(c, q.min, q.max, join(path, "min")) && read_time_ranges(c, j, path, times, q);
}

bool read_quantities(Checker& c, const json& root, Manifest& m) {
  CFD_MEMBER(qs, root, "", "quantities");
  if (!c.array(*qs, "quantities")) return false;
  if (qs->empty()) return c.fail("quantities", "expected at least the _flags quantity");
  if (qs->size() > 0xffff) return c.fail("quantities", "more than 65535 quantities");
  m.quantities.resize(qs->size());
  std::set<std::string> names;
  for (size_t i = 0; i < qs->size(); ++i) {
    const std::string path = at("quantities", i);
    if (!read_quantity(c, (*qs)[i], path, m.times.size(), m.quantities[i])) return false;
    if (!names.insert(m.quantities[i].name).second)
      return c.fail(join(path, "name"), "\"" + m.quantities[i].name + "\" appears twice");
    const bool last = i + 1 == qs->size();
    if ((m.quantities[i].kind == "flags") != last)
      return c.fail(path, last ? "the last quantity must be _flags" : "_flags must be the last quantity");
  }
  return true;
}

bool read_tiles(Checker& c, const json& j, const std::string& path, const Manifest& m, const Quantity& q,
                RegionTiles& t) {
  const size_t lods = static_cast<size_t>(m.max_lod) + 1;
  const char* why = " (max_lod+1)";
  if (!c.object(j, path)) return false;
  CFD_MEMBER(bytes, j, path, "bytes");
  if (!c.array(*bytes, join(path, "bytes"), lods, why)) return false;
  t.bytes.resize(lods);
  for (size_t l = 0; l < lods; ++l)
    if (!c.unsigned_int((*bytes)[l], at(join(path, "bytes"), l), t.bytes[l])) return false;
  if (q.kind == "flags") {
    CFD_MEMBER(inferred, j, path, "inferred");
    if (!c.array(*inferred, join(path, "inferred"), lods, why)) return false;
    t.inferred.resize(lods);
    for (size_t l = 0; l < lods; ++l)
      if (!c.integer((*inferred)[l], at(join(path, "inferred"), l), t.inferred[l], 0,
                     tile_voxels(static_cast<int>(l), 0)))
        return false;
    return true;
  }
  CFD_MEMBER(mn, j, path, "min");
  CFD_MEMBER(mx, j, path, "max");
  if (!c.array(*mn, join(path, "min"), lods, why) || !c.array(*mx, join(path, "max"), lods, why)) return false;
  t.min.resize(lods);
  t.max.resize(lods);
  for (size_t l = 0; l < lods; ++l)
    if (!read_stat(c, (*mn)[l], at(join(path, "min"), l), q, t.min[l]) ||
        !read_stat(c, (*mx)[l], at(join(path, "max"), l), q, t.max[l]) ||
        !ordered(c, t.min[l], t.max[l], at(join(path, "min"), l)))
      return false;
  return true;
}

bool read_region(Checker& c, const json& j, const std::string& path, const Manifest& m, Region& r) {
  const auto region = c.members(j, path, "id", "index", "bounds", "cells", "tiles");
  if (!region) return false;
  const auto [id, index, bounds, cells, tiles] = *region;
  if (!c.integer(*id, join(path, "id"), r.id, 0, m.grid.count() - 1)) return false;
  const auto expected = m.grid.index(r.id);
  if (!c.array(*index, join(path, "index"), 3)) return false;
  for (size_t d = 0; d < 3; ++d) {
    if (!c.integer((*index)[d], at(join(path, "index"), d), r.index[d])) return false;
    if (r.index[d] != expected[d])
      return c.fail(at(join(path, "index"), d),
                    "region " + std::to_string(r.id) + " has index " + std::to_string(expected[d]) + " on this axis");
  }
  if (!c.box(*bounds, join(path, "bounds"), r.bounds)) return false;
  const Box want = m.grid.region_box(r.id);
  for (int d = 0; d < 3; ++d)
    if (!nearly_equal(r.bounds.min[d], want.min[d]) || !nearly_equal(r.bounds.max[d], want.max[d]))
      return c.fail(join(path, "bounds"), "not the grid's box of region " + std::to_string(r.id) + " (min " +
                                              vec_text(want.min) + ", max " + vec_text(want.max) + ")");
  if (!c.integer(*cells, join(path, "cells"), r.cells, 1)) return false;
  const std::string tiles_path = join(path, "tiles");
  if (!c.object(*tiles, tiles_path)) return false;
  for (const auto& [key, value] : tiles->items())
    if (m.quantity_index(key) < 0) return c.fail(join(tiles_path, key), "not a quantity of this dataset");
  r.tiles.resize(m.quantities.size());
  for (size_t q = 0; q < m.quantities.size(); ++q) {
    const Quantity& quantity = m.quantities[q];
    const json* t = c.member(*tiles, tiles_path, quantity.name);
    if (!t || !read_tiles(c, *t, join(tiles_path, quantity.name), m, quantity, r.tiles[q])) return false;
  }
  return true;
}

bool read_regions(Checker& c, const json& root, Manifest& m) {
  CFD_MEMBER(regions, root, "", "regions");
  if (!c.array(*regions, "regions")) return false;
  m.regions.resize(regions->size());
  for (size_t i = 0; i < regions->size(); ++i) {
    if (!read_region(c, (*regions)[i], at("regions", i), m, m.regions[i])) return false;
    if (i > 0 && m.regions[i].id <= m.regions[i - 1].id)
      return c.fail(join(at("regions", i), "id"), std::to_string(m.regions[i].id) + " is not above the previous id " +
                                                      std::to_string(m.regions[i - 1].id) + " (ascending, no repeats)");
  }
  CFD_MEMBER(empty, root, "", "empty_regions");
  if (!c.array(*empty, "empty_regions")) return false;
  m.empty_regions.resize(empty->size());
  for (size_t i = 0; i < empty->size(); ++i) {
    const std::string path = at("empty_regions", i);
    if (!c.integer((*empty)[i], path, m.empty_regions[i], 0, m.grid.count() - 1)) return false;
    if (i > 0 && m.empty_regions[i] <= m.empty_regions[i - 1]) return c.fail(path, "not ascending");
    if (m.region(m.empty_regions[i]))
      return c.fail(path, "region " + std::to_string(m.empty_regions[i]) + " is also listed in regions");
  }
  if (static_cast<int64_t>(m.regions.size() + m.empty_regions.size()) != m.grid.count())
    return c.fail("empty_regions", std::to_string(m.empty_regions.size()) + " empty + " +
                                       std::to_string(m.regions.size()) + " non-empty regions, but the grid has " +
                                       std::to_string(m.grid.count()));
  return true;
}

// The index holds one tile per (time, non-empty region, quantity, lod), and the pack is its
// header plus exactly the tile bytes the regions list (summed over the times).
bool check_totals(Checker& c, const Manifest& m) {
  const uint64_t tiles = m.regions.size() * m.quantities.size() * (static_cast<uint64_t>(m.max_lod) + 1);
  if (m.index_entries != tiles * m.times.size())
    return c.fail("index.entries", std::to_string(m.index_entries) + ", but regions x quantities x (max_lod+1) x " +
                                       "times = " + std::to_string(tiles * m.times.size()));
  uint64_t sum = sizeof(PackHeader);
  for (const auto& r : m.regions)
    for (const auto& t : r.tiles)
      for (uint64_t b : t.bytes) sum += b;
  if (sum != m.pack_bytes)
    return c.fail("pack.bytes", std::to_string(m.pack_bytes) + ", but the 64-byte header plus the tile bytes in " +
                                    "regions make " + std::to_string(sum));
  return true;
}

bool read_geometry(Checker& c, const json& root, Manifest& m) {
  const json* geometry = c.member(root, "", "geometry", false);
  if (!geometry) return true;  // a case without walls
  if (!c.array(*geometry, "geometry")) return false;
  m.geometry.resize(geometry->size());
  for (size_t i = 0; i < geometry->size(); ++i) {
    const std::string path = at("geometry", i);
    const json& g = (*geometry)[i];
    GeometryFile& out = m.geometry[i];
    const auto file_info = c.members(g, path, "file", "bytes", "patches", "triangles", "origin");
    if (!file_info) return false;
    const auto [file, bytes, patches, triangles, origin] = *file_info;
    if (!c.file_name(*file, join(path, "file"), out.file) || !c.unsigned_int(*bytes, join(path, "bytes"), out.bytes) ||
        !c.array(*patches, join(path, "patches")) || !c.integer(*triangles, join(path, "triangles"), out.triangles) ||
        !c.vec3(*origin, join(path, "origin"), out.origin))
      return false;
    out.patches.resize(patches->size());
    for (size_t p = 0; p < patches->size(); ++p)
      if (!c.string((*patches)[p], at(join(path, "patches"), p), out.patches[p])) return false;
  }
  return true;
}

#undef CFD_MEMBER

}  // namespace

std::optional<Manifest> manifest_from_json(const json& j, std::string& error) {
  Checker c;
  Manifest m;
  auto done = [&]() -> std::optional<Manifest> {
    error = c.error;
    return std::nullopt;
  };
  if (!c.object(j, "(manifest)")) return done();
  const json* format = c.member(j, "", "format");
  std::string s;
  if (!format || !c.string(*format, "format", s)) return done();
  if (s != "cfdtiles-dataset") {
    c.fail("format", "\"" + s + "\" is not \"cfdtiles-dataset\"");
    return done();
  }
  const json* version = c.member(j, "", "version");
  int64_t v = 0;
  if (!version || !c.integer(*version, "version", v)) return done();
  if (v < kOldestManifestVersion || v > kManifestVersion) {
    c.fail("version", std::to_string(v) + " is not supported (this build reads versions " +
                          std::to_string(kOldestManifestVersion) + " to " + std::to_string(kManifestVersion) + ")");
    return done();
  }
  if (!read_source(c, j, m) || !read_grid(c, j, m) || !read_files(c, j, m) || !read_quantities(c, j, m) ||
      !read_regions(c, j, m) || !check_totals(c, m) || !read_geometry(c, j, m))
    return done();
  if (const json* build = c.member(j, "", "build", false)) {
    if (!c.object(*build, "build")) return done();
    m.build = *build;
  } else {
    m.build = json::object();
  }
  error.clear();
  return m;
}

std::optional<Manifest> parse_manifest(std::string_view text, std::string& error) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    // The message carries nlohmann's byte position of the syntax error.
    error = std::string("not valid JSON: ") + e.what();
    return std::nullopt;
  } catch (const std::bad_alloc&) {
    error = "not enough memory to parse the manifest";
    return std::nullopt;
  }
  return manifest_from_json(j, error);
}

std::optional<Manifest> read_manifest_file(const std::string& path, std::string& error) {
  std::ifstream f(path, std::ios::binary);
  if (!f) {
    error = path + ": cannot open";
    return std::nullopt;
  }
  std::ostringstream text;
  text << f.rdbuf();
  if (f.bad()) {
    error = path + ": read error";
    return std::nullopt;
  }
  auto m = parse_manifest(text.str(), error);
  if (!m) error = path + ": " + error;
  return m;
}

}  // namespace cfdtiles
