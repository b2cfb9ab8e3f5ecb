// The files of one polyMesh and its fields, each written by one function that returns its size on disk.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <unordered_set>

#include "foam_file.hpp"
#include "submesh.hpp"

namespace cfdtiles::synth {

namespace fs = std::filesystem;

uint64_t write_points(const SubMesh& m, const fs::path& mesh_dir, const FoamFormat& fmt);
uint64_t write_faces(const SubMesh& m, const fs::path& mesh_dir, const FoamFormat& fmt);
// owner and neighbour, written together from one pass.
uint64_t write_owner_neighbour(const SubMesh& m, const fs::path& mesh_dir, const FoamFormat& fmt);
uint64_t write_boundary(const SubMesh& m, const fs::path& mesh_dir, const FoamFormat& fmt);

// Analytic p in a time directory; cells whose base cell index is in nan_base get NaN (first child only).
// `k`: the time's position among --times (analytic.hpp).
uint64_t write_pressure(const SubMesh& m, const fs::path& time_dir, const std::string& time, int k,
                        const FoamFormat& fmt, const std::unordered_set<int64_t>& nan_base);
uint64_t write_velocity(const SubMesh& m, const fs::path& time_dir, const std::string& time, int k,
                        const FoamFormat& fmt);
// 0/p and 0/U with uniform values.
uint64_t write_uniform_fields(const SubMesh& m, const fs::path& zero_dir, const FoamFormat& fmt);

// system/controlDict, fvSchemes, fvSolution (and decomposeParDict when nprocs > 1).
uint64_t write_system(const fs::path& case_dir, const FoamFormat& fmt, const std::string& end_time, int nprocs,
                      int axis);

}  // namespace cfdtiles::synth
