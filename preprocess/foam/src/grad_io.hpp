#pragma once
// The streams both gradient strategies read and write: the faces in chunks (with owners and,
// for internal faces, neighbours), the cells' initial rows in cell order (centre and volume
// from the geometry file, the fields' values), and the results, buffered per output.
#include <glm/vec3.hpp>
#include <memory>
#include <vector>

#include "grad_rows.hpp"
#include "mesh_files.hpp"

namespace cfdtiles::foam {

inline constexpr size_t kFaceChunk = 1 << 15;

struct FaceChunk {
  int64_t first = 0;  // face index of the chunk's first face
  size_t n = 0, n_internal = 0;
  std::vector<int64_t> offsets, labels, own, nei;
};

class FaceChunks {
 public:
  // Faces [first, last) of the piece (first: the start of a part, e.g. the boundary faces).
  FaceChunks(const std::filesystem::path& mesh_dir, const MeshInfo& mesh, int64_t first, int64_t last);
  bool next(FaceChunk& c);

 private:
  const MeshInfo& mesh_;
  FaceReader faces_;
  ListFile owner_, neighbour_;
  int64_t done_, last_;
};

// The cells' initial rows in cell order: centre and volume (from the geometry file or a centre
// stream, which is then copied to the keep file if one is given), and the fields' values.
class RowSource {
 public:
  RowSource(const GradPass& p, const RowLayout& layout);
  // The next n cells' rows into rows (n * layout.size doubles).
  void next(size_t n, double* rows);
  // Checks that every field ended with the last cell.
  void finish();

 private:
  void geometry(size_t n);
  const GradPass& p_;
  const RowLayout& layout_;
  std::vector<std::unique_ptr<FieldStream>> streams_;
  std::vector<double> geo_;
  std::vector<glm::dvec3> centres_;  // read from the centre stream, not yet used
  std::vector<double> volumes_;
  size_t centre_pos_ = 0;
  std::vector<std::vector<double>> values_;
  int64_t done_ = 0;
};

// The patch of each boundary face, walking the faces in increasing order.
class PatchCursor {
 public:
  explicit PatchCursor(const MeshInfo& mesh);
  // The patch index and the face's index in it; FoamError for a face in no patch.
  std::pair<size_t, size_t> at(int64_t face, const std::filesystem::path& where);

 private:
  const MeshInfo& mesh_;
  std::vector<size_t> by_start_;
  size_t cursor_ = 0;
};

}  // namespace cfdtiles::foam
