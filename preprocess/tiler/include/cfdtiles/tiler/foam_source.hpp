#pragma once
// The OpenFOAM reader (cfdtiles/foam/case.hpp) as a CellSource and GeometrySource: each
// piece's centre stream zipped with the quantities' streams (fields, their components and
// magnitudes, derived quantities: cfdtiles/foam/quantities.hpp) of the first chosen time, then
// those of each later time.
#include <optional>
#include <string>
#include <vector>

#include "cfdtiles/tiler/cell_source.hpp"
#include "cfdtiles/tiler/options.hpp"
#include "cfdtiles/foam/case.hpp"
#include "cfdtiles/foam/quantities.hpp"

namespace cfdtiles::build {

// The quantities of `times` (numeric order): the first with the cell centres (and, with
// `weights`, their volumes), the others values only. Derived quantities are computed while a
// piece is read (prepare_time() does what must come first: a decomposed case's cells across the
// processor patches of the pieces to be read); their computation gives the centres, which the
// first time then reads.
class FoamCellSource : public CellSource {
 public:
  FoamCellSource(const foam::Case& c, std::vector<std::string> times, foam::Quantities& quantities,
                 foam::CentreMethod centres, bool weights, std::filesystem::path temp_dir);
  const std::vector<QuantitySpec>& quantities() const override { return quantities_; }
  int64_t cell_count() const override { return cells_; }
  size_t piece_count() const override { return case_.piece_count(); }
  size_t time_count() const override { return times_.size(); }
  bool weights() const override { return weights_; }
  bool computes() const override { return q_.derives(); }
  PreparedWork prepare_time(size_t time, uint64_t memory, unsigned threads, const std::filesystem::path& scratch,
                            const std::function<void(int64_t, int64_t)>& progress,
                            const PieceSelection& pieces) const override;
  std::unique_ptr<PieceReader> open_piece(size_t piece, uint64_t reader_memory, unsigned reader_threads) const override;
  std::unique_ptr<PieceReader> open_values(size_t piece, size_t time, uint64_t reader_memory,
                                           unsigned reader_threads) const override;

 private:
  std::vector<std::unique_ptr<foam::FieldStream>> streams(size_t piece, const std::string& time,
                                                          const foam::DeriveOptions& opt) const;
  std::vector<int> components() const;
  foam::DeriveOptions derive_options(uint64_t memory, unsigned threads) const;
  mutable std::filesystem::path scratch_;  // where the derivation keeps its files (prepare_time)
  const foam::Case& case_;
  std::vector<std::string> times_;
  foam::Quantities& q_;
  std::vector<QuantitySpec> quantities_;
  foam::CentreMethod centres_;
  bool weights_;
  std::filesystem::path temp_dir_;
  int64_t cells_ = 0;
};

// Boundary faces of the patches of type `wall` (merged by name over the pieces).
class FoamWallSource : public GeometrySource {
 public:
  explicit FoamWallSource(const foam::Case& c);
  const std::vector<std::string>& patch_names() const override { return names_; }
  void for_each_face(const std::function<void(size_t, std::span<const glm::dvec3>)>& face) const override;

 private:
  const foam::Case& case_;
  std::vector<std::string> names_;
};

// Path, times, layout, input bytes (polyMesh files + the files of the fields read, of every
// piece at every time) and, with point_bounds, the bounding box of the points (streams the
// points once; not needed when the study area is given).
SourceInfo describe_source(const foam::Case& c, const std::vector<std::string>& times,
                           const std::vector<std::string>& fields, bool point_bounds);

}  // namespace cfdtiles::build
