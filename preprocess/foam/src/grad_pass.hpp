#pragma once
// Gauss gradients of one piece's fields and what is made of them (Q, vorticity), with bounded
// memory. Per cell a row (centre, volume, each field's value, its gradient sum, the limiter's
// state); per face: the face value by linear interpolation (boundary faces: the patch value),
// its flux Sf phi_f added to the owner's sum and taken from the neighbour's (internal faces
// first, then the boundary ones, as OpenFOAM sums them), the neighbours' min/max; with a
// cellLimited scheme each face then limits its cells' gradient components (minmax); a cell's
// result is its sum / V (times the limiter) made into Q, vorticity or the gradient itself.
// Two strategies (grad_strategies.hpp): a window of rows for OpenFOAM's own face order (every
// mesh OpenFOAM writes) when the window is small, and a table of all rows otherwise.
// Face geometry and per-face values run on all threads; the sums are then added on one thread in
// face order, so the result does not depend on the thread count.
#include <filesystem>
#include <functional>
#include <glm/vec3.hpp>
#include <vector>

#include "cfdtiles/foam/case.hpp"
#include "cfdtiles/foam/derive.hpp"
#include "patch_values.hpp"
#include "point_store.hpp"
#include "shared_faces.hpp"

namespace cfdtiles::foam {

int result_components(GradResult r, int field_components);

struct GradInput {
  int components = 1;                            // 1 (scalar field) or 3 (vector field)
  std::filesystem::path file;                    // the field file at the time
  std::vector<PatchValues> patches;              // per mesh patch
  std::vector<std::vector<double>> halo_values;  // per mesh patch: processor patches' neighbour cell values
  std::vector<double> limiter_k;                 // distinct coefficients of the cellLimited schemes asked for
};

struct GradOutputSpec {
  size_t input = 0;  // index into GradPass::inputs
  int limiter = -1;  // -1: Gauss linear; otherwise an index into that input's limiter_k
  GradResult result = GradResult::gradient;
};

using GradStrategy = DeriveOptions::Strategy;

struct GradPass {
  std::filesystem::path mesh_dir;
  const MeshInfo* mesh = nullptr;
  // The cells' centres and volumes: a geometry file (cells * 4 doubles: centre, volume), or a
  // centre stream of OpenFOAM's centres, optionally copied to `keep_geometry` for later times.
  const TempFile* geometry = nullptr;
  CentreStream* centres = nullptr;
  TempFile* keep_geometry = nullptr;
  // The faces' geometry from `centres` when it is the ordered stream (available()): the window
  // strategy then takes it from there instead of computing it again.
  SharedFaces* shared_faces = nullptr;
  std::vector<std::vector<glm::dvec3>> halo_centres;  // per mesh patch: processor patches' neighbour cell centres
  std::vector<GradInput> inputs;
  std::vector<GradOutputSpec> outputs;
  uint64_t memory_budget = 256ull << 20;
  unsigned threads = 1;
  std::filesystem::path temp_dir;
  GradStrategy strategy = GradStrategy::automatic;  // tests force one
};

// Cells in order with their centre, volume and each output's values.
struct GradChunk {
  int64_t first = 0;
  std::vector<glm::dvec3> centres;
  std::vector<double> volumes;
  std::vector<std::vector<double>> values;  // per output: cells * result_components
  size_t size() const { return centres.size(); }
  void clear() {
    centres.clear();
    volumes.clear();
    for (auto& v : values) v.clear();
  }
};

class GradStrategyImpl;

// The passes as a stream: next() runs them as far as the next cells need. The window strategy
// is chosen when the faces are in OpenFOAM's order and its window fits the budget (a scan of the
// owner and neighbour lists says so before anything is computed), or when asked; otherwise the
// table.
class GradCells {
 public:
  explicit GradCells(GradPass pass);
  ~GradCells();
  bool next(GradChunk& chunk);
  bool windowed() const { return windowed_; }

 private:
  GradPass pass_;
  std::unique_ptr<GradStrategyImpl> impl_;
  bool windowed_ = false;
  int64_t written_ = 0;
};

}  // namespace cfdtiles::foam
