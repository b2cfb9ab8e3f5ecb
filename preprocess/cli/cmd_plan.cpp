// `cfdtiles-preprocess plan`: what a build would produce (region grid, tile sizes, raw
// bytes per LoD) for given bounds or a case's points, without reading any field data.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "cfdtiles/text_format.hpp"
#include "args.hpp"
#include "cfdtiles/grid.hpp"
#include "command.hpp"

// The CASE form needs the OpenFOAM reader; its include path comes with the cfdtiles_foam
// target, which cfdtiles-preprocess links whenever it exists (preprocess/cli/CMakeLists.txt).
#if __has_include("cfdtiles/foam/case.hpp")
#include "cfdtiles/foam/case.hpp"
#define CFDTILES_PLAN_HAS_FOAM 1
#else
#define CFDTILES_PLAN_HAS_FOAM 0
#endif

namespace cfdtiles::cli {
namespace {

const char* kDescription =
    "Prints the region grid a build would use and the raw (uncompressed) size of its tiles,\n"
    "without reading field data. With CASE the study area is the bounding box of the case's\n"
    "mesh points (the points file is streamed once).\n"
    "  cfdtiles-preprocess plan (CASE | --bounds xmin,ymin,zmin,xmax,ymax,zmax) --region-size M [options]\n"
    "Tile counts assume every region holds cells; regions without cells get no tiles, so the\n"
    "totals are upper bounds. Bytes: values as float32 (N components per voxel) plus the\n"
    "one-byte-per-voxel _flags tile, halo included.";

void declare(Args& a) {
  a.positional("CASE", "an OpenFOAM case (or --bounds)", false)
      .value("bounds", "B", "study area as six comma-separated numbers (instead of CASE)")
      .value("region-size", "M", "requested region edge m; n = max(1, round(L/m)) per axis")
      .value("max-lod", "L", "finest LoD, 2^L voxels per axis (default 5, at most 9)")
      .value("halo", "H", "halo voxels per side, 0 or 1 (default 1)")
      .value("fields-components", "N", "float components over all fields, e.g. p + U = 4 (default 1)")
      .flag("json", "print the plan as JSON");
}

constexpr int kDefaultMaxLod = 5;
constexpr int64_t kMaxComponents = 1024;

Box parse_bounds(const Args& args) {
  const auto items = args.get_list("bounds");
  if (items.size() != 6)
    throw UsageError("option --bounds: expected 6 numbers xmin,ymin,zmin,xmax,ymax,zmax, got " +
                     std::to_string(items.size()));
  double v[6];
  for (int i = 0; i < 6; ++i) v[i] = parse_double("bounds", items[i]);
  return Box{{v[0], v[1], v[2]}, {v[3], v[4], v[5]}};
}

Box case_bounds(const std::string& dir) {
#if CFDTILES_PLAN_HAS_FOAM
  const foam::Bounds b = foam::Case::open(dir).point_bounds();
  if (b.empty()) throw std::runtime_error(dir + ": the case has no mesh points");
  return Box{b.min, b.max};
#else
  throw std::runtime_error("plan " + dir +
                           ": this cfdtiles-preprocess was built without the OpenFOAM reader (cfdtiles_foam); "
                           "pass --bounds instead");
#endif
}

std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

struct LodRow {
  int lod;
  int64_t edge, voxels;
  uint64_t value_bytes, flags_bytes, tiles, total_bytes;
};

int run(const Args& args) {
  const auto pos = args.positionals();
  if (pos.size() > 1) throw UsageError("expected at most one CASE, got " + std::to_string(pos.size()));
  const bool has_bounds = args.get("bounds").has_value();
  if (has_bounds == !pos.empty()) throw UsageError("give either CASE or --bounds (exactly one)");
  const auto m = args.get_double("region-size");
  if (!m) throw UsageError("option --region-size is required");
  const int64_t max_lod = args.get_int("max-lod").value_or(kDefaultMaxLod);
  const int64_t halo = args.get_int("halo").value_or(1);
  const int64_t components = args.get_int("fields-components").value_or(1);
  if (components < 1 || components > kMaxComponents)
    throw UsageError("option --fields-components: expected 1.." + std::to_string(kMaxComponents) + ", got " +
                     std::to_string(components));
  if (max_lod < 0 || max_lod > 64) throw UsageError("option --max-lod: " + std::to_string(max_lod) + " is not 0..9");
  if (halo != 0 && halo != 1) throw UsageError("option --halo: expected 0 or 1, got " + std::to_string(halo));
  const Box bounds = has_bounds ? parse_bounds(args) : case_bounds(pos[0]);

  RegionGrid grid;
  try {
    grid = RegionGrid::make(bounds, *m);
    check_max_lod(static_cast<int>(max_lod), static_cast<int>(halo), static_cast<int>(components));
  } catch (const std::invalid_argument& e) {
    throw UsageError(e.what());
  }

  std::vector<LodRow> rows;
  uint64_t total = 0;
  const auto tiles = static_cast<uint64_t>(grid.count());
  for (int lod = 0; lod <= max_lod; ++lod) {
    LodRow r{lod, tile_edge(lod, static_cast<int>(halo)), tile_voxels(lod, static_cast<int>(halo)), 0, 0, tiles, 0};
    r.value_bytes = static_cast<uint64_t>(r.voxels) * static_cast<uint64_t>(components) * 4;
    r.flags_bytes = static_cast<uint64_t>(r.voxels);
    r.total_bytes = (r.value_bytes + r.flags_bytes) * tiles;
    total += r.total_bytes;
    rows.push_back(r);
  }

  if (args.flag("json")) {
    nlohmann::json j;
    j["bounds"] = {{"min", {bounds.min.x, bounds.min.y, bounds.min.z}},
                   {"max", {bounds.max.x, bounds.max.y, bounds.max.z}}};
    j["requested_size"] = *m;
    j["dims"] = grid.dims;
    j["region_size"] = {grid.size.x, grid.size.y, grid.size.z};
    j["regions"] = grid.count();
    j["max_lod"] = max_lod;
    j["halo"] = halo;
    j["components"] = components;
    nlohmann::json lods = nlohmann::json::array();
    for (const auto& r : rows)
      lods.push_back({{"lod", r.lod},
                      {"edge", r.edge},
                      {"voxels", r.voxels},
                      {"value_bytes_per_tile", r.value_bytes},
                      {"flags_bytes_per_tile", r.flags_bytes},
                      {"tiles", r.tiles},
                      {"total_bytes", r.total_bytes}});
    j["lods"] = std::move(lods);
    j["total_bytes"] = total;
    std::cout << j.dump(2) << "\n";
    return 0;
  }

  std::ostringstream o;
  const glm::dvec3 L = bounds.extent();
  o << "study area   min (" << num(bounds.min.x) << ", " << num(bounds.min.y) << ", " << num(bounds.min.z) << ")  max ("
    << num(bounds.max.x) << ", " << num(bounds.max.y) << ", " << num(bounds.max.z) << ")\n"
    << "extent       " << num(L.x) << " x " << num(L.y) << " x " << num(L.z) << "\n"
    << "region size  requested " << num(*m) << ", actual " << num(grid.size.x) << " x " << num(grid.size.y) << " x "
    << num(grid.size.z) << "\n"
    << "region grid  " << grid.dims[0] << " x " << grid.dims[1] << " x " << grid.dims[2] << " = " << grid.count()
    << " regions\n"
    << "tiles        halo " << halo << ", " << components << " float32 component(s) per voxel + 1 flags byte\n\n";
  char line[200];
  std::snprintf(line, sizeof line, "%3s %6s %12s %14s %12s %10s %18s\n", "lod", "edge", "voxels", "value B/tile",
                "flags B/tile", "tiles", "total B");
  o << line;
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line, "%3d %6lld %12lld %14llu %12llu %10llu %18llu %12s\n", r.lod,
                  static_cast<long long>(r.edge), static_cast<long long>(r.voxels),
                  static_cast<unsigned long long>(r.value_bytes), static_cast<unsigned long long>(r.flags_bytes),
                  static_cast<unsigned long long>(r.tiles), static_cast<unsigned long long>(r.total_bytes),
                  human_bytes(static_cast<double>(r.total_bytes), 2).c_str());
    o << line;
  }
  o << "\nall LoDs     " << total << " bytes (" << human_bytes(static_cast<double>(total), 2)
    << ") raw, at most; zstd and empty regions make the dataset smaller\n";
  std::cout << o.str();
  return 0;
}

const Registration reg{"plan", "region grid and raw tile sizes for bounds or a case, without reading fields",
                       kDescription, declare, run};

}  // namespace
}  // namespace cfdtiles::cli
