#pragma once
// Gauss gradients of one piece's fields and what is made of them (Q, vorticity), in passes
// over the faces with bounded memory.
//
//   fill       one row per cell (centre, volume, each field's value, its gradient sum, the
//              limiter's state) in a CellTable, in cell order;
//   gradient   the faces in file order (internal, then boundary in patch order, as OpenFOAM
//              sums them): face value by linear interpolation (boundary: the patch value), its
//              flux Sf phi_f added to the owner's sum and taken from the neighbour's, and the
//              neighbours' min/max for the limiter;
//   limiter    (cellLimited schemes only) the faces again: each face limits the owner's and
//              the neighbour's gradient components (minmax);
//   output     the cells in order: gradient = sum / V (times the limiter), then Q, vorticity or
//              the gradient itself, appended to the output files.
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
  TempFile* out = nullptr;  // receives cells * result_components doubles, cell order
};

struct GradPass {
  std::filesystem::path mesh_dir;
  const MeshInfo* mesh = nullptr;
  const TempFile* geometry = nullptr;                // cells * 4 doubles: centre, volume
  std::vector<std::vector<glm::dvec3>> halo_centres;  // per mesh patch: processor patches' neighbour cell centres
  std::vector<GradInput> inputs;
  std::vector<GradOutputSpec> outputs;
  uint64_t memory_budget = 256ull << 20;
  unsigned threads = 1;
  std::filesystem::path temp_dir;
};

// Runs the passes; the output files are appended to (callers give them empty). `progress`, if
// set, is called with the part of the work done (0 to 1).
void run_grad_pass(const GradPass& pass, const std::function<void(double)>& progress = {});

}  // namespace cfdtiles::foam
