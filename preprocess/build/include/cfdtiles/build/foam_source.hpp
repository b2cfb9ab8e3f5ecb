#pragma once
// The OpenFOAM reader (cfdtiles/foam/case.hpp) as a CellSource and GeometrySource: each
// piece's centre stream zipped with the field streams of the first chosen time, then the
// field streams of each later time.
#include <optional>
#include <string>
#include <vector>

#include "cfdtiles/build/cell_source.hpp"
#include "cfdtiles/build/options.hpp"
#include "cfdtiles/foam/case.hpp"

namespace cfdtiles::build {

// The fields to build: `wanted` by name (an unknown name is an error listing the available
// fields), or all volScalarField/volVectorField of `time` when `wanted` is empty.
std::vector<foam::FieldInfo> select_fields(const foam::Case& c, const std::string& time,
                                           const std::vector<std::string>& wanted);

// The fields of `times` (numeric order): the first with the cell centres, the others values only.
class FoamCellSource : public CellSource {
 public:
  FoamCellSource(const foam::Case& c, std::vector<std::string> times, std::vector<foam::FieldInfo> fields,
                 foam::CentreMethod centres, std::filesystem::path temp_dir);
  const std::vector<QuantitySpec>& quantities() const override { return quantities_; }
  int64_t cell_count() const override { return cells_; }
  size_t piece_count() const override { return case_.piece_count(); }
  size_t time_count() const override { return times_.size(); }
  std::unique_ptr<PieceReader> open_piece(size_t piece, uint64_t reader_memory, unsigned reader_threads) const override;
  std::unique_ptr<PieceReader> open_values(size_t piece, size_t time, uint64_t reader_memory,
                                           unsigned reader_threads) const override;

 private:
  foam::ReadOptions read_options(uint64_t reader_memory, unsigned reader_threads) const;
  const foam::Case& case_;
  std::vector<std::string> times_;
  std::vector<foam::FieldInfo> fields_;
  std::vector<QuantitySpec> quantities_;
  foam::CentreMethod centres_;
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

// Path, times, layout, input bytes (polyMesh files + the chosen fields' files of every piece
// at every time) and, with point_bounds, the bounding box of the points (streams the points
// once; not needed when the study area is given).
SourceInfo describe_source(const foam::Case& c, const std::vector<std::string>& times,
                           const std::vector<foam::FieldInfo>& fields, bool point_bounds);

}  // namespace cfdtiles::build
