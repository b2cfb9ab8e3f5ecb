#pragma once
// `cfdtiles-preprocess build` without the command line: CellSource (+ wall geometry) in,
// dataset directory out. Stages: grid + memory plan → for each time of the source: the
// source's own preparation (derived quantities on the mesh) → pass 1
// bin (bin_pass; the first time locates the cells, the others reuse where they went) →
// pass 2 halo parts (region_pass, with --halo 1) → pass 3 tiles into the pack (region_pass)
// → geometry.glb → manifest.json → rename into place (dataset_writer). The memory a time
// needs is freed before the next, so the peak does not grow with the number of times. With
// BuildOptions::append the times go after those of an existing dataset (append_base).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "cfdtiles/tiler/cell_source.hpp"
#include "cfdtiles/tiler/options.hpp"
#include "cfdtiles/manifest.hpp"

namespace cfdtiles::build {

inline constexpr const char* kToolName = "cfdtiles-preprocess 0.1.0";

struct BuildResult {
  bool cancelled = false;  // SIGINT/SIGTERM: nothing was written at `out`
  std::filesystem::path out;
  int64_t cells = 0;                        // per time
  int64_t cells_binned = 0, cells_outside = 0;  // at the first time
  int64_t cells_skipped = 0;                // NaN/Inf, all times together
  std::vector<std::string> times_built;     // this run's times
  std::vector<double> seconds_per_time;     // wall, from a time's read to its last tile
  size_t times_kept = 0;                    // times of the extended dataset (--append)
  int64_t regions = 0, regions_nonempty = 0;
  uint64_t tiles = 0;
  uint64_t input_bytes = 0, output_bytes = 0, pack_bytes = 0, bucket_bytes = 0, geometry_bytes = 0;
  int64_t triangles = 0;
  // Phases summed over the times.
  double seconds_read = 0, seconds_bin = 0, seconds_lod = 0, seconds_write = 0, seconds_geometry = 0, seconds_total = 0;
  double seconds_derive = 0;  // derived quantities (CellSource::prepare_time), before each time's read
  int read_threads = 1, lod_threads = 1;
  int64_t regions_per_partition = 1;
  uint64_t peak_rss = 0;        // at the end
  uint64_t peak_rss_bin = 0;    // after pass 1 (reader + bucket buffers)
  uint64_t peak_rss_tiles = 0;  // after the tile passes
  double reduction_percent() const {
    return input_bytes > 0 ? 100.0 * (1.0 - static_cast<double>(output_bytes) / static_cast<double>(input_bytes)) : 0;
  }
};

// Throws on bad options or data (std::invalid_argument for parameters, std::runtime_error /
// std::system_error for data and I/O); returns cancelled=true when interrupted. In every
// failure the temporary dataset directory is removed.
BuildResult run_build(const CellSource& cells, const GeometrySource* geometry, const SourceInfo& info,
                      const BuildOptions& options);

}  // namespace cfdtiles::build
