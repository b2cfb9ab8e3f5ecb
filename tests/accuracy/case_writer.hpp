#pragma once
// Writes small ASCII OpenFOAM cases for the extreme-value tests: a block of nx*ny*nz
// axis-aligned hex cells (optionally with some cells left out, to get empty regions), one
// wall patch around it, and volScalarFields whose value per cell the test chooses exactly
// (±1e30, subnormals, NaN, Inf, constants) — things cfdtiles-synth's analytic fields cannot.
#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace cfdtiles::testing {

struct BlockCase {
  std::array<int, 3> cells{4, 4, 4};
  std::array<double, 3> origin{0, 0, 0};
  std::array<double, 3> size{1, 1, 1};
  // Cell (i, j, k) exists when keep(i, j, k); default: all.
  std::function<bool(int, int, int)> keep;
  std::string time = "1";
};

struct ScalarField {
  std::string name;
  // Value of cell (i, j, k); written with 17 significant digits ("nan"/"inf" for non-finite).
  std::function<double(int, int, int)> value;
};

// Writes constant/polyMesh and TIME/<field> for each field under dir (created). Returns the
// number of cells written. Throws std::runtime_error when a file cannot be written.
int64_t write_block_case(const std::filesystem::path& dir, const BlockCase& c, const std::vector<ScalarField>& fields);

// Centre of cell (i, j, k) as the writer computes it (box centre of the written points).
std::array<double, 3> block_cell_centre(const BlockCase& c, int i, int j, int k);

}  // namespace cfdtiles::testing
