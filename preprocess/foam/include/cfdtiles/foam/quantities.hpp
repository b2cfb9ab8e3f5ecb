#pragma once
// The quantities a user asks for by name (`--fields`), resolved against a case:
//
//   NAME                a volScalarField or volVectorField of the time folder, read as it is
//                       (a field of that name always wins over the forms below)
//   NAME.C              a component: x y z of a vector; xx xy xz yy yz zz of a symmTensor;
//                       xx xy xz yx yy yz zx zy zz of a tensor; ii of a sphericalTensor
//   mag(NAME)           the magnitude, as OpenFOAM's mag() (a symmTensor's off-diagonal
//                       components count twice)
//   Q, vorticity        the Q-criterion and the vorticity of U (Q(NAME), vorticity(NAME): of
//                       the velocity NAME), computed on the mesh (derive.hpp)
//   grad(NAME)          the gradient of a scalar field (a vector); of a vector field a tensor,
//                       of which a component or the magnitude can be built
// and the components and magnitudes of those: vorticity.z, mag(vorticity), grad(p).x,
// grad(U).xy, mag(grad(U)). Each quantity is a scalar or a vector in the dataset.
//
// The gradient schemes are the case's (system/fvSchemes: grad(NAME) for grad and Q, curl(NAME)
// for vorticity, as OpenFOAM's function objects ask), or one given for all.
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cfdtiles/foam/case.hpp"
#include "cfdtiles/foam/derive.hpp"

namespace cfdtiles::foam {

class SharedCells;

struct QuantityDef {
  std::string name;  // as asked for (the dataset's quantity name)
  enum class Source { field, derived } source = Source::field;
  std::string field;        // the field read (the input of a derived quantity)
  std::string field_class;  // its class at the first time
  // Of the field's values or the derivation's result: scalar, vector, sphericalTensor,
  // symmTensor or tensor, and its number of components.
  std::string value_type = "scalar";
  int value_components = 1;
  int component = -1;  // the one picked, or -1
  bool magnitude = false;
  int components = 1;  // of the quantity: 1 or 3
  std::vector<double> dimensions;
  std::string units;
  size_t request = 0;  // derived: index of its DeriveRequest
  std::string scheme;  // derived: the gradient scheme used
};

struct QuantityOptions {
  std::optional<std::string> grad_scheme;  // replaces every gradSchemes entry
};

class Quantities {
 public:
  // `names` empty: every readable volScalarField and volVectorField of `time` (the others are
  // listed in skipped()). FoamError naming the quantity, the time and what is wrong otherwise.
  Quantities(const Case& c, const std::string& time, const std::vector<std::string>& names, QuantityOptions opt);
  ~Quantities();

  const std::vector<QuantityDef>& defs() const { return defs_; }
  const std::vector<std::string>& skipped() const { return skipped_; }
  // The fields read, each once, with their class at the first time.
  std::vector<std::pair<std::string, std::string>> input_fields() const;
  bool derives() const { return derivation_ != nullptr; }
  // The pieces prepare(.., wanted) passes over and their cells (Derivation::prepare_pieces; none
  // and 0 without derived quantities).
  std::vector<size_t> prepare_pieces(const PieceSelection& wanted = std::nullopt) const;
  int64_t prepare_work(const PieceSelection& wanted = std::nullopt) const;

  // What the derived quantities of `time` need before open() of the pieces in `wanted`
  // (nullopt: every piece; Derivation::prepare).
  void prepare(const std::string& time, const DeriveOptions& opt, const std::function<void(int64_t)>& progress = {},
               const PieceSelection& wanted = std::nullopt);
  // Values of quantity q in `piece` at `time`, cell order, `components` per cell. The derived
  // quantities of a piece share one computation (its memory and threads: `opt` of the first
  // open): open them all, then read them in step. Thread-safe for different pieces.
  std::unique_ptr<FieldStream> open(size_t piece, const std::string& time, size_t q,
                                    const DeriveOptions& opt = {}) const;
  // The piece's centres (and volumes): with derived quantities, those their computation makes
  // (read in step with them, at `time`); otherwise the piece's own centre stream.
  std::unique_ptr<CentreStream> centres(size_t piece, const std::string& time, const ReadOptions& ro,
                                        const DeriveOptions& opt = {}) const;

 private:
  std::shared_ptr<SharedCells> shared(size_t piece, const std::string& time, const DeriveOptions& opt) const;
  const Case& case_;
  std::vector<QuantityDef> defs_;
  std::vector<std::string> skipped_;
  std::vector<DeriveRequest> requests_;
  std::unique_ptr<Derivation> derivation_;
  std::string prepared_;
  mutable std::mutex mu_;
  mutable std::map<std::pair<size_t, std::string>, std::weak_ptr<SharedCells>> shared_;
};

// OpenFOAM's magSqr weights per component of a value type ("symmTensor": the off-diagonals
// count twice; "sphericalTensor": its component three times; otherwise 1 each).
std::vector<double> magnitude_weights(const std::string& value_type, int components);
// The value type of a field class ("volSymmTensorField" -> "symmTensor"); empty for none.
std::string value_type_of(const std::string& field_class);

// Applies a definition's component / magnitude to values of value_components per cell.
std::unique_ptr<FieldStream> select_components(std::unique_ptr<FieldStream> in, const QuantityDef& def);

}  // namespace cfdtiles::foam
