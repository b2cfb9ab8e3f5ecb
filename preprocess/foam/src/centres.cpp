#include "centres.hpp"

#include <algorithm>
#include <string>

#include "buckets.hpp"
#include "geometry.hpp"
#include "mesh_files.hpp"
#include "point_store.hpp"

namespace cfdtiles::foam {
namespace {

constexpr size_t kFaceChunk = 1 << 15;

struct FaceRec {  // one side of one face, as seen from `cell`
  glm::dvec3 centre;
  glm::dvec3 area;  // pointing out of `cell`
  uint32_t cell;
  uint32_t pad;
};

struct PointRec {  // one point of one of the cell's faces
  uint32_t cell;
  uint32_t pad;
  int64_t point;
};

// Streams faces + owner + neighbour in lockstep and calls emit(face, owner, neighbour or -1,
// face labels, count) for every face.
template <class Emit>
void face_pass(const std::filesystem::path& mesh_dir, const MeshInfo& mesh, Emit&& emit) {
  FaceReader faces(find_file(mesh_dir, "faces"), mesh.n_points);
  ListFile owner(find_file(mesh_dir, "owner"), Elem::label, {"labelList"}, "owner");
  ListFile neighbour(find_file(mesh_dir, "neighbour"), Elem::label, {"labelList"}, "neighbour");
  if (faces.size() != mesh.n_faces || owner.list().size() != mesh.n_faces ||
      neighbour.list().size() != mesh.n_internal_faces)
    throw FoamError(mesh_dir.string() + ": the polyMesh files changed while reading");
  std::vector<int64_t> offsets, labels, own(kFaceChunk), nei(kFaceChunk);
  int64_t face = 0;
  for (;;) {
    size_t n = faces.next(kFaceChunk, offsets, labels);
    if (n == 0) break;
    owner.list().read_labels(own.data(), n, 0, mesh.n_cells);
    size_t n_int = static_cast<size_t>(std::clamp<int64_t>(mesh.n_internal_faces - face, 0, static_cast<int64_t>(n)));
    neighbour.list().read_labels(nei.data(), n_int, 0, mesh.n_cells);
    for (size_t i = 0; i < n; ++i)
      emit(face + static_cast<int64_t>(i), own[i], i < n_int ? nei[i] : int64_t{-1}, labels.data() + offsets[i],
           static_cast<size_t>(offsets[i + 1] - offsets[i]));
    face += static_cast<int64_t>(n);
  }
  owner.list().finish();
  neighbour.list().finish();
}

// Cells per range so that one range's records fit half the budget (1.5x margin).
int64_t cells_per_range(const MeshInfo& mesh, uint64_t budget, double rec_bytes_per_side, double sides_per_face) {
  if (mesh.n_cells == 0) return 1;
  double sides = sides_per_face * static_cast<double>(mesh.n_faces + mesh.n_internal_faces);
  double per_cell = 1.5 * rec_bytes_per_side * sides / static_cast<double>(mesh.n_cells) + 64.0;
  double cells = static_cast<double>(budget / 2) / per_cell;
  return std::clamp<int64_t>(static_cast<int64_t>(cells), 1024, int64_t{1} << 31);
}

class CentreStreamImpl : public CentreStream {
 public:
  CentreStreamImpl(std::filesystem::path mesh_dir, MeshInfo mesh, ReadOptions opt)
      : mesh_dir_(std::move(mesh_dir)), mesh_(std::move(mesh)), opt_(std::move(opt)) {}

  bool next(std::vector<glm::dvec3>& out, size_t max_cells) override {
    out.clear();
    if (!started_) start();
    while (pos_ == range_.size()) {
      if (next_range_ >= range_count()) return false;
      finalize(next_range_++);
      pos_ = 0;
    }
    size_t n = std::min(std::max<size_t>(1, max_cells), range_.size() - pos_);
    out.assign(range_.begin() + static_cast<std::ptrdiff_t>(pos_),
               range_.begin() + static_cast<std::ptrdiff_t>(pos_ + n));
    first_ = range_first_ + static_cast<int64_t>(pos_);
    pos_ += n;
    return true;
  }
  int64_t first_cell() const override { return first_; }

 private:
  size_t range_count() const { return faces_ ? faces_->ranges() : points_ ? point_recs_->ranges() : 0; }

  void start() {
    started_ = true;
    if (mesh_.n_cells == 0) return;
    points_ = std::make_unique<PointStore>(find_file(mesh_dir_, "points"), opt_.memory_budget, opt_.temp_dir);
    if (static_cast<int64_t>(points_->size()) != mesh_.n_points)
      throw FoamError(mesh_dir_.string() + ": the points file changed while reading");
    const glm::dvec3* pts = points_->data();
    uint64_t buffers = opt_.memory_budget / 2;
    if (opt_.centres == CentreMethod::openfoam) {
      faces_ = std::make_unique<Buckets<FaceRec>>(
          mesh_.n_cells, cells_per_range(mesh_, opt_.memory_budget, sizeof(FaceRec), 1.0), buffers, opt_.temp_dir);
      faces_->reserve(static_cast<uint64_t>(mesh_.n_faces + mesh_.n_internal_faces));
      face_pass(mesh_dir_, mesh_, [&](int64_t, int64_t own, int64_t nei, const int64_t* f, size_t n) {
        FaceRec r{};
        face_centre_area(pts, f, n, r.centre, r.area);
        faces_->add(own, r);
        if (nei >= 0) {
          r.area = -r.area;
          faces_->add(nei, r);
        }
      });
    } else {
      double pts_per_face = mesh_.n_faces ? 4.0 : 1.0;
      point_recs_ = std::make_unique<Buckets<PointRec>>(
          mesh_.n_cells, cells_per_range(mesh_, opt_.memory_budget, sizeof(PointRec), pts_per_face), buffers,
          opt_.temp_dir);
      face_pass(mesh_dir_, mesh_, [&](int64_t, int64_t own, int64_t nei, const int64_t* f, size_t n) {
        for (size_t i = 0; i < n; ++i) {
          point_recs_->add(own, PointRec{0, 0, f[i]});
          if (nei >= 0) point_recs_->add(nei, PointRec{0, 0, f[i]});
        }
      });
    }
  }

  [[noreturn]] void fail_empty_cell(int64_t cell) const {
    throw FoamError(mesh_dir_.string() + ": cell " + std::to_string(cell) +
                    " has no faces (owner/neighbour never name it), expected every cell below " +
                    std::to_string(mesh_.n_cells) + " to have faces");
  }

  void finalize(size_t r) {
    if (faces_) {
      finalize_openfoam(r);
    } else {
      finalize_vertex_average(r);
    }
  }

  void finalize_openfoam(size_t r) {
    range_first_ = faces_->begin(r);
    size_t n = static_cast<size_t>(faces_->end(r) - range_first_);
    std::vector<FaceRec> recs = faces_->take(r);
    std::vector<glm::dvec3> cest(n, glm::dvec3(0.0));
    std::vector<int32_t> count(n, 0);
    for (const FaceRec& f : recs) {
      cest[f.cell] += f.centre;
      ++count[f.cell];
    }
    for (size_t c = 0; c < n; ++c) {
      if (count[c] == 0) fail_empty_cell(range_first_ + static_cast<int64_t>(c));
      cest[c] /= static_cast<double>(count[c]);
    }
    std::vector<PyramidSum> sums(n);
    for (const FaceRec& f : recs) sums[f.cell].add(f.centre, f.area, cest[f.cell]);
    range_.resize(n);
    for (size_t c = 0; c < n; ++c) range_[c] = sums[c].centre(cest[c]);
  }

  void finalize_vertex_average(size_t r) {
    range_first_ = point_recs_->begin(r);
    size_t n = static_cast<size_t>(point_recs_->end(r) - range_first_);
    std::vector<PointRec> recs = point_recs_->take(r);
    std::sort(recs.begin(), recs.end(), [](const PointRec& a, const PointRec& b) {
      return a.cell != b.cell ? a.cell < b.cell : a.point < b.point;
    });
    range_.assign(n, glm::dvec3(0.0));
    std::vector<int32_t> count(n, 0);
    const glm::dvec3* pts = points_->data();
    for (size_t i = 0; i < recs.size(); ++i) {
      if (i > 0 && recs[i].cell == recs[i - 1].cell && recs[i].point == recs[i - 1].point) continue;
      range_[recs[i].cell] += pts[recs[i].point];
      ++count[recs[i].cell];
    }
    for (size_t c = 0; c < n; ++c) {
      if (count[c] == 0) fail_empty_cell(range_first_ + static_cast<int64_t>(c));
      range_[c] /= static_cast<double>(count[c]);
    }
  }

  std::filesystem::path mesh_dir_;
  MeshInfo mesh_;
  ReadOptions opt_;
  bool started_ = false;
  std::unique_ptr<PointStore> points_;
  std::unique_ptr<Buckets<FaceRec>> faces_;
  std::unique_ptr<Buckets<PointRec>> point_recs_;
  size_t next_range_ = 0;
  std::vector<glm::dvec3> range_;
  int64_t range_first_ = 0;
  size_t pos_ = 0;
  int64_t first_ = 0;
};

}  // namespace

std::unique_ptr<CentreStream> make_centre_stream(const std::filesystem::path& mesh_dir, const MeshInfo& mesh,
                                                 const ReadOptions& opt) {
  return std::make_unique<CentreStreamImpl>(mesh_dir, mesh, opt);
}

}  // namespace cfdtiles::foam
