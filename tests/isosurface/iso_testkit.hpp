#pragma once
// Helpers of the iso-surface tests: datasets of analytic fields built in the test (cells at
// the finest voxel centres, so LoD max holds the field's values there), a mesh's area,
// bounds and edge topology, the voxels as one dense grid, and VTK's surface of that grid.
#include <array>
#include <filesystem>
#include <functional>
#include <glm/geometric.hpp>
#include <string>
#include <vector>

#include "cfdtiles/tiler/options.hpp"
#include "cfdtiles/isosurface/extract.hpp"

namespace cfdtiles::iso::testing {

struct FieldCase {
  Box area{{0, 0, 0}, {64, 64, 64}};
  double region_size = 16;
  int max_lod = 4;  // cells at the voxel centres of this LoD
  int halo = 1;
  Encoding encoding = Encoding::f32;
  // p and a second scalar q at a point; cells for which skip() is true are left out.
  std::function<double(const glm::dvec3&)> p, q;
  std::function<bool(const glm::dvec3&)> skip;
};

// Builds the dataset at `out`: scalars p and q, and vector U = (q, 0, 0) (magnitude |q|).
void build_field(const FieldCase& c, const std::filesystem::path& out);

struct Dataset {
  Manifest manifest;
  PackReader pack;
};
Dataset open_dataset(const std::filesystem::path& dir);

ResolvedIso resolved(const Manifest& m, const std::string& quantity, double value, int lod,
                     std::optional<std::string> color_by = std::nullopt);

struct Topology {
  double area = 0;
  std::array<double, 6> bounds{};  // x0 y0 z0 x1 y1 z1 of the vertices
  size_t open_edges = 0;           // used by one triangle
  size_t overused_edges = 0;       // used by more than two
  size_t misoriented_edges = 0;    // used twice in the same direction
  size_t repeated_vertex = 0;      // triangles with a repeated index
  size_t zero_area = 0;            // triangles of zero area in float32
  size_t duplicate_positions = 0;  // distinct vertices at the same float32 position
  int64_t euler = 0;               // V - E + F
  std::vector<std::array<float, 6>> open;  // the open edges' end points
};
Topology topology(const IsoMesh& mesh);

struct Dense {
  std::array<int64_t, 3> samples{};
  std::array<double, 3> first{}, spacing{};  // relative to the dataset's origin, as the mesh
  std::vector<float> values;                  // x fastest; NaN where no region has data
};
Dense dense_samples(const Dataset& d, const std::string& quantity, int lod);

struct VtkSurface {
  int64_t triangles = 0;
  double area = 0;
  std::array<double, 6> bounds{};
};
// Runs tests/isosurface/vtk_reference.py with Debian's python3 (python3-vtk9).
VtkSurface vtk_surface(const Dense& grid, double value, const std::filesystem::path& scratch);

// Runs a program (absolute path or a name in CFDTILES_BIN_DIR); exit status, stderr in `err`.
int run_program(const std::vector<std::string>& argv, std::string& err);

std::string read_file(const std::filesystem::path& p);

class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace cfdtiles::iso::testing
