#pragma once
// Quantities derived from a field's gradient on the mesh (Q-criterion, vorticity, grad(p)),
// computed per cell as OpenFOAM computes them: the Gauss gradient with linear interpolation to
// the faces, optionally cell-limited (the case's gradSchemes entry), boundary faces from the
// patch fields (see patch_values.hpp: written values, zeroGradient, symmetry, noSlip, empty,
// and the neighbouring piece's cells across processor patches).
//
// Streamed out of core like the cell centres: a piece's cells come out in order while its
// centres, volumes and gradients are computed (a pass over the faces behind the centre stream;
// with a cellLimited scheme the faces are limited behind that), holding the rows of a window of
// cells for OpenFOAM's face order, or all rows in a bounded table otherwise (grad_pass.hpp).
// Nothing depends on the thread count.
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <glm/vec3.hpp>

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
  uint64_t memory_budget = 256ull << 20;  // peak of the passes' own buffers (centre stream included)
  unsigned threads = 0;                   // 0: one per core
  std::filesystem::path temp_dir;         // empty: the system's
  // More times will be opened: keep each piece's centres and volumes (a temp file, 32 B per
  // cell) from its first open(), so that the later times do not compute them again.
  bool keep_geometry = false;
  // Which of the two gradient strategies (grad_pass.hpp); tests force each.
  enum class Strategy { automatic, window, table } strategy = Strategy::automatic;
};

// The pieces a build opens, by index into the case's pieces; nullopt: every piece.
using PieceSelection = std::optional<std::vector<size_t>>;

// The cells of a piece in order, with OpenFOAM's centres and volumes and each request's values.
class DerivedCells {
 public:
  virtual ~DerivedCells() = default;
  // Computes the next cells (as many as the passes finish at a time); false at the end.
  virtual bool next() = 0;
  virtual int64_t first_cell() const = 0;
  virtual const std::vector<glm::dvec3>& centres() const = 0;
  virtual const std::vector<double>& volumes() const = 0;
  virtual const std::vector<double>& values(size_t request) const = 0;  // cells * components(request)
};

class Derivation {
 public:
  Derivation(const Case& c, std::vector<DeriveRequest> requests);
  ~Derivation();
  Derivation(const Derivation&) = delete;
  Derivation& operator=(const Derivation&) = delete;

  // What open() needs at `time` besides the piece itself: the fields checked (in every piece),
  // and for a decomposed case the cells across the processor patches of the pieces in `wanted`
  // (nullopt: every piece). Those need the centres of the pieces across their processor
  // patches: the first call that wants a piece passes over its mesh and the meshes of the
  // pieces across (prepare_pieces()), keeping the wanted pieces' centres in temp files in
  // opt.temp_dir; every call then reads those pieces' values at `time`. Only the wanted
  // pieces can then be opened. `progress`, if set, is called with the cells done of
  // prepare_work(wanted).
  void prepare(const std::string& time, const DeriveOptions& opt, const std::function<void(int64_t)>& progress = {},
               const PieceSelection& wanted = std::nullopt);
  // The pieces prepare(.., wanted) passes over (ascending; none for a reconstructed case or
  // once an earlier call did), and their cells (0 when prepare() has nothing to compute).
  std::vector<size_t> prepare_pieces(const PieceSelection& wanted = std::nullopt) const;
  int64_t prepare_work(const PieceSelection& wanted = std::nullopt) const;
  // The piece's cells at `time` (prepared, and wanted by that prepare(); std::logic_error
  // otherwise); the gradient passes run as they are read. Thread-safe for different pieces.
  std::unique_ptr<DerivedCells> open(size_t piece, const std::string& time, const DeriveOptions& opt) const;

  size_t request_count() const;
  int components(size_t request) const;  // 3 k (gradient of a k-component field), 1 (Q), 3 (vorticity)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cfdtiles::foam
