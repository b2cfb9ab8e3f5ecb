#pragma once
// Quantities derived from a field's gradient on the mesh (Q-criterion, vorticity, grad(p)),
// computed per cell as OpenFOAM computes them: the Gauss gradient with linear interpolation to
// the faces, optionally cell-limited (the case's gradSchemes entry), boundary faces from the
// patch fields (see patch_values.hpp: written values, zeroGradient, symmetry, noSlip, empty,
// and the neighbouring piece's cells across processor patches).
//
// Streamed out of core like the cell centres: each piece's centres and volumes are computed
// once (the first time), kept in a temp file, and every time then costs a pass over the faces
// (two with a cellLimited scheme) with the cells' rows in a bounded table (cell_table.hpp).
// Results go to temp files and are read back as FieldStreams; nothing depends on the thread
// count.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cfdtiles/foam/case.hpp"

namespace cfdtiles::foam {

// fvc::grad's scheme: `Gauss linear`, or `cellLimited Gauss linear k` (minmax limiter, 0 <= k <= 1).
struct GradScheme {
  bool limited = false;
  double k = 1.0;
  std::string text;  // as written, for messages and the manifest
  bool operator==(const GradScheme& o) const { return limited == o.limited && (!limited || k == o.k); }
};
// The scheme of a gradSchemes value; nullopt for one cfdtiles does not compute.
std::optional<GradScheme> parse_grad_scheme(const std::string& text);
// The gradSchemes entry OpenFOAM uses for `key` ("grad(U)"; fvc::curl asks for "curl(U)"):
// the key itself, else the last pattern that matches, else `default`, from the case's
// system/fvSchemes. FoamError naming the file, the key and the scheme when there is none or
// it is not one cfdtiles computes.
GradScheme case_grad_scheme(const Case& c, const std::string& key);

enum class GradResult { gradient, q_criterion, vorticity };

struct DeriveRequest {
  std::string field;  // a volScalarField or volVectorField (vorticity, Q: a vector field)
  GradScheme scheme;
  GradResult result = GradResult::gradient;
};

struct DeriveOptions {
  uint64_t memory_budget = 256ull << 20;  // peak of the passes' own buffers
  unsigned threads = 0;                   // 0: one per core
  std::filesystem::path temp_dir;         // empty: the system's
};

class Derivation {
 public:
  Derivation(const Case& c, std::vector<DeriveRequest> requests);
  ~Derivation();
  Derivation(const Derivation&) = delete;
  Derivation& operator=(const Derivation&) = delete;

  // Computes every request at `time` (replacing the previous time's results). `progress`, if
  // set, is called with the cells done so far (of total_work()). The first call's temp_dir
  // holds the centres kept for the later times.
  void compute(const std::string& time, const DeriveOptions& opt, const std::function<void(int64_t)>& progress = {});
  // Cells of work one compute() does (the first also computes the centres).
  int64_t total_work(bool first) const;
  bool computed() const;

  size_t request_count() const;
  int components(size_t request) const;  // 3 k (gradient of a k-component field), 1 (Q), 3 (vorticity)
  // Values of the last computed time, cell order.
  std::unique_ptr<FieldStream> open(size_t piece, size_t request) const;
  // The piece's centres and volumes (OpenFOAM's), kept from the first compute().
  std::unique_ptr<CentreStream> open_centres(size_t piece) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cfdtiles::foam
