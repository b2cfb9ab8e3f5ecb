#pragma once
// The accuracy evaluation: every cell of an OpenFOAM case against every LoD of one or more
// datasets built from it (e.g. one per encoding). The case is streamed piece by piece in
// chunks, twice (field ranges first, then centres + fields); tiles come from an LRU with a
// byte cap, so memory is bounded by the cap plus a chunk of cells.
#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "cfdtiles/accuracy/error_stats.hpp"
#include "cfdtiles/foam/case.hpp"

namespace cfdtiles::accuracy {

struct Options {
  std::optional<std::string> time;      // default: the time the (first) dataset was built from
  double rel_eps = 1e-6;                // mean_rel leaves out cells with |old| < rel_eps * field range
  uint64_t cache_bytes = 512ull << 20;  // decoded tiles kept, all datasets together
  size_t chunk_cells = size_t{1} << 16;
  foam::CentreMethod centres = foam::CentreMethod::openfoam;  // must match the build
};

// kTrilinear is the flag-aware sampler (inferred texels left out, sampler.hpp); without a
// `_flags` quantity in the dataset it equals kTrilinearPlain, what a GPU LINEAR sampler gives.
enum Method { kNearest = 0, kTrilinear = 1, kTrilinearPlain = 2 };
inline constexpr int kMethods = 3;
enum RegionClass { kAll = 0, kDense = 1, kSparse = 2 };
inline constexpr const char* kMethodNames[kMethods] = {"nearest", "trilinear", "trilinear_plain"};
inline constexpr const char* kClassNames[3] = {"all", "dense", "sparse"};

// A metric is a scalar field ("p"), a vector's magnitude ("|U|": error of |new| - |old|) or a
// vector's difference norm ("U": |new - old|, normalised by the range of |U|).
struct Metric {
  std::string name, quantity, kind;  // kind: "scalar", "magnitude", "vector"
  double min = 0, max = 0;           // of the original cells (finite ones)
  double range() const { return max - min; }
};

struct LodBytes {
  int64_t tiles = 0;
  uint64_t stored = 0, raw = 0;
  uint64_t voxels = 0;  // all tiles, halo included, times components
};

struct QuantityReport {
  std::string name, encoding;
  int components = 1;
  std::vector<LodBytes> lods;
};

using LodResult = std::array<std::array<ErrorSummary, 3>, kMethods>;  // [method][class]

struct DatasetReport {
  std::filesystem::path dir;
  int max_lod = 0, halo = 1;
  bool has_flags = true;  // false: no `_flags` quantity, so "trilinear" is plain trilinear
  std::array<int64_t, 3> dims{};
  double region_size = 0;
  int64_t median_cells = 0;  // dense = regions with cells >= median of the non-empty regions
  int64_t dense_regions = 0, sparse_regions = 0, dense_cells = 0, sparse_cells = 0;
  int64_t cells_without_tiles = 0;   // cell centres in a region the dataset has no tiles for
  int64_t cells_outside_bounds = 0;  // cell centres outside the dataset's study area (not compared)
  std::vector<QuantityReport> quantities;
  std::vector<Metric> metrics;
  std::vector<std::vector<LodResult>> results;  // [metric][lod]
  uint64_t cache_hits = 0, cache_misses = 0, cache_peak_bytes = 0;
};

struct Report {
  std::filesystem::path case_dir;
  std::string time;
  int64_t cells = 0;
  std::vector<std::pair<std::string, int64_t>> invalid_cells;  // per field: non-finite values skipped
  double rel_eps = 0;
  double seconds = 0;
  std::vector<DatasetReport> datasets;
};

// Throws (std::runtime_error / foam::FoamError) with a message naming the file on bad input.
Report evaluate(const std::filesystem::path& case_dir, const std::vector<std::filesystem::path>& datasets,
                const Options& opt);

}  // namespace cfdtiles::accuracy
