#pragma once
// manifest.json (schema in docs/dataset-format.md): the C++ model, writer and validating
// reader. The reader returns an error message naming the bad property (e.g.
// "regions[3].tiles.p.bytes: expected 6 entries (max_lod+1), got 5"), never throws.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfdtiles/codec.hpp"
#include "cfdtiles/grid.hpp"

namespace cfdtiles {

// The dataset format version (the pack's and index's too). 2 added predicted tiles; a
// version 1 dataset is read as it is (none of its tiles is predicted).
inline constexpr int kManifestVersion = 2;
inline constexpr int kOldestManifestVersion = 1;
inline constexpr const char* kFlagsQuantity = "_flags";

// A quantity's range at one time (scalar: 1 value; vector: x, y, z, magnitude).
struct TimeRange {
  std::vector<double> min, max;
  int64_t invalid_cells = 0;
};

struct Quantity {
  std::string name;
  std::string kind;  // "scalar", "vector", "flags"
  int components = 1;
  Encoding encoding = Encoding::f32;
  bool shuffle = true;
  std::vector<double> dimensions;  // 7 SI exponents
  std::string units;
  std::vector<double> min, max;    // over all times; scalar: 1 value; vector: x, y, z, magnitude; flags: empty
  int64_t invalid_cells = 0;       // summed over the times
  std::vector<TimeRange> time_ranges;  // parallel to Manifest::times; empty for flags
  bool predicted = false;  // tiles of LoD >= 1 predicted from parent and flags (tile_predict.hpp)
};

// A region's tiles of one quantity over all times: the manifest's size does not grow with
// the number of times (per-time, per-tile figures are in the index entries).
struct RegionTiles {
  std::vector<uint64_t> bytes;               // per lod, summed over the times
  std::vector<std::vector<double>> min, max; // per lod, over all times; 1 value (scalar) or 4 (vector)
  std::vector<int64_t> inferred;             // flags only: inferred voxels per lod (the most of any time)
};

struct Region {
  int64_t id = 0;
  std::array<int64_t, 3> index{};
  Box bounds;
  int64_t cells = 0;               // cells binned at the first time
  std::vector<RegionTiles> tiles;  // parallel to Manifest::quantities
};

struct GeometryFile {
  std::string file;
  uint64_t bytes = 0;
  std::vector<std::string> patches;
  int64_t triangles = 0;
  glm::dvec3 origin{0.0};
};

struct Manifest {
  // source
  std::string source_path, source_time;  // source_time: the first of `times`
  int64_t source_cells = 0;
  bool source_decomposed = false;
  uint64_t input_bytes = 0;

  RegionGrid grid;  // bounds, requested size, dims, size
  int max_lod = 0;
  int halo = 1;
  std::vector<std::string> times;  // OpenFOAM's names, numeric order, unique
  uint64_t pack_bytes = 0;
  uint64_t index_entries = 0;
  std::vector<Quantity> quantities;  // `_flags` last
  std::vector<Region> regions;       // non-empty, ascending id
  std::vector<int64_t> empty_regions;
  std::vector<GeometryFile> geometry;
  nlohmann::json build;  // free-form build statistics

  int quantity_index(const std::string& name) const;  // -1 if absent
  int64_t time_index(std::string_view name) const;     // position in `times` (exact name), -1 if absent
  const Region* region(int64_t id) const;             // binary search; nullptr if empty/absent
};

nlohmann::json to_json(const Manifest& m);
// Parses and validates (types, ranges, consistency with the grid). nullopt + error on failure.
std::optional<Manifest> manifest_from_json(const nlohmann::json& j, std::string& error);
std::optional<Manifest> parse_manifest(std::string_view text, std::string& error);
std::optional<Manifest> read_manifest_file(const std::string& path, std::string& error);

}  // namespace cfdtiles
