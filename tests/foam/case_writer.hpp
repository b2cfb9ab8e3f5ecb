#pragma once
// Writes small OpenFOAM cases for the reader tests, in every format variant the reader must
// handle, plus an independent (array-based, test-side) implementation of OpenFOAM's cell
// centre definition to check the reader's streaming one against.
#include <cstdint>
#include <filesystem>
#include <glm/vec3.hpp>
#include <string>
#include <vector>

namespace cfdtiles::foam::testing {

struct TestPatch {
  std::string name, type;
  int64_t start = 0, size = 0;
};

struct TestMesh {
  std::vector<glm::dvec3> points;
  std::vector<std::vector<int64_t>> faces;
  std::vector<int64_t> owner, neighbour;
  std::vector<TestPatch> patches;
  int64_t n_cells = 0;
};

// nx*ny*nz hex cells over [0,nx]x[0,ny]x[0,nz], interior points moved by multiples of 1/16
// (exact in float too, so 32-bit scalar files hold the same coordinates). Cell index
// i + nx*(j + ny*k); internal faces in OpenFOAM's upper-triangular order, one wall patch.
// `z0` shifts the block (used to build a 2-processor decomposition of one block).
TestMesh hex_block(int nx, int ny, int nz, bool distort = true, int k_begin = 0, int k_end = -1);

// Cell A = [0,2]^3 beside four cells [2,4]x[..]x[..] of size 2x1x1: A's x=2 face is split in
// four (a split-hex polyhedron with 9 faces, two of them pentagons... as after refinement).
TestMesh split_hex();

struct Variant {
  bool binary = false;
  int label_bits = 32;
  int scalar_bits = 64;
  bool gz = false;             // every file gzipped
  bool mixed_gz = false;       // every other file gzipped
  bool write_arch = true;      // binary: omit arch to exercise inference
  bool compact = true;         // binary faces as faceCompactList (else faceList)
  bool inline_counts = false;  // ascii: "N(" on one line instead of "N\n("
  std::string name() const;
};

// Writes constant/polyMesh and, in `time`, the fields p (volScalarField = 0.25 * cell),
// U (volVectorField = (cell, -cell, 0.5 cell)) and T (uniform 300).
void write_case(const std::filesystem::path& dir, const TestMesh& mesh, const Variant& v, const std::string& time = "1",
                int64_t first_cell_value = 0);

// OpenFOAM's face/cell centre definition over whole arrays (the reference).
std::vector<glm::dvec3> reference_centres(const TestMesh& mesh);
// Mean of each cell's unique points.
std::vector<glm::dvec3> reference_vertex_average(const TestMesh& mesh);

}  // namespace cfdtiles::foam::testing
