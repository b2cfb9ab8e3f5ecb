#pragma once
// Steps of the build (build_pipeline.cpp) that a driver other than run_build reuses (the
// distributed build, preprocess/mpi): the option checks, the manifest's quantity list, the
// manifest's build record and its other fields, and the wall geometry file. Same code, so the same output.
#include <chrono>
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "cfdtiles/tiler/build_pipeline.hpp"
#include "cfdtiles/tiler/progress.hpp"
#include "cfdtiles/tiler/series_stats.hpp"

namespace cfdtiles::build {

// std::invalid_argument naming the option that is out of range.
void check_options(const BuildOptions& o, const std::vector<QuantitySpec>& qs);
std::vector<Quantity> manifest_quantities(const std::vector<QuantitySpec>& qs, const BuildOptions& o);
nlohmann::json build_stats(const BuildResult& r, const BuildOptions& o);
// The manifest's fields that follow from the source and the built tiles (grid, LoDs,
// quantities, times, regions, empty regions, index size), the output's figures in r, and
// m.build; m.geometry and m.input_bytes are the caller's. nonempty_index: -1 for an empty region.
void finish_manifest(Manifest& m, BuildResult& r, const BuildOptions& o, const SourceInfo& info, const RegionGrid& grid,
                     const std::vector<QuantitySpec>& qs, const SeriesStats& series,
                     const std::vector<int64_t>& nonempty_index, const std::filesystem::path& temp_dir,
                     std::chrono::steady_clock::time_point start);
// Writes out_dir/geometry.glb (when the source has wall faces) and lists it in m.geometry.
void write_geometry(const GeometrySource* geometry, const Box& area, const std::filesystem::path& scratch,
                    const std::filesystem::path& out_dir, Progress& progress, Manifest& m, BuildResult& r);

}  // namespace cfdtiles::build
