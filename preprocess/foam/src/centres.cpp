#include "centres.hpp"

#include <algorithm>
#include <cmath>
#include <string>
#include <thread>

#include "buckets.hpp"
#include "face_records.hpp"
#include "geometry.hpp"
#include "mesh_files.hpp"
#include "point_store.hpp"
#include "shared_faces.hpp"

namespace cfdtiles::foam {
namespace {

constexpr size_t kFaceChunk = 1 << 15;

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

// Cells per range. `records` is the expected number of records in all with one range. When
// they fit 90% of `avail` there is one range (no write buffers needed). Otherwise the face
// pass holds write buffers of avail/2 and the ranges, read back one at a time after the
// buffers are released, take 80% of avail each (with a 1.5x margin for uneven cells).
int64_t cells_per_range(const MeshInfo& mesh, uint64_t avail, double rec_bytes, double records) {
  if (mesh.n_cells == 0) return 1;
  constexpr double kPerCell = 60.0;  // the finalize arrays: cEst, count, pyramid sums
  double cells = static_cast<double>(mesh.n_cells);
  if (rec_bytes * records + kPerCell * cells <= 0.9 * static_cast<double>(avail)) return mesh.n_cells;
  double per_cell = 1.5 * rec_bytes * records / cells + kPerCell;
  double per_range = 0.8 * static_cast<double>(avail) / per_cell;
  // At most kMaxRanges temp files: a budget far too small for the mesh is exceeded instead.
  constexpr double kMaxRanges = 1024;
  per_range = std::max(per_range, std::ceil(cells / kMaxRanges));
  return std::clamp<int64_t>(static_cast<int64_t>(per_range), 16, int64_t{1} << 31);
}

class CentreStreamImpl : public RangeCentreStream {
 public:
  CentreStreamImpl(std::filesystem::path mesh_dir, MeshInfo mesh, ReadOptions opt)
      : mesh_dir_(std::move(mesh_dir)), mesh_(std::move(mesh)), opt_(std::move(opt)) {}

 private:
  size_t ranges() const override { return faces_ ? faces_->ranges() : point_recs_ ? point_recs_->ranges() : 0; }

  void start() override {
    if (mesh_.n_cells == 0) return;
    points_ = open_points(mesh_dir_, mesh_, opt_);
    const glm::dvec3* pts = points_->data();
    const uint64_t avail = record_budget(opt_.memory_budget, points_->resident_bytes());
    const uint64_t buffers = avail / 2;
    if (opt_.centres == CentreMethod::openfoam) {
      auto faces = static_cast<double>(mesh_.n_faces);
      faces_ = std::make_unique<Buckets<FaceRec>>(mesh_.n_cells, cells_per_range(mesh_, avail, sizeof(FaceRec), faces),
                                                  buffers, opt_.temp_dir);
      if (faces_->ranges() == 1) faces_->reserve(static_cast<uint64_t>(mesh_.n_faces));
      face_pass(mesh_dir_, mesh_, [&](int64_t, int64_t own, int64_t nei, const int64_t* f, size_t n) {
        points_->touch(f, n);
        FaceRec r;
        face_centre_area(pts, f, n, r.centre, r.area);
        place_face(r, own, nei, faces_->cells(), [&](size_t range, const FaceRec& rec, bool) { faces_->add(range, rec); });
      });
      faces_->seal();
      points_.reset();  // the records hold all that the ranges need
    } else {
      auto records = 2.0 * 4.0 * static_cast<double>(mesh_.n_faces);  // ~4 points a face, 2 sides
      point_recs_ = std::make_unique<Buckets<PointRec>>(
          mesh_.n_cells, cells_per_range(mesh_, avail, sizeof(PointRec), records), buffers, opt_.temp_dir);
      const CellRanges& cells = point_recs_->cells();
      face_pass(mesh_dir_, mesh_, [&](int64_t, int64_t own, int64_t nei, const int64_t* f, size_t n) {
        points_->touch(f, n);
        size_t ro = cells.range_of(own);
        size_t rn = nei >= 0 ? cells.range_of(nei) : 0;
        for (size_t i = 0; i < n; ++i) {
          point_recs_->add(ro, PointRec{cells.local(own, ro), 0, f[i]});
          if (nei >= 0) point_recs_->add(rn, PointRec{cells.local(nei, rn), 0, f[i]});
        }
      });
      point_recs_->seal();
      points_->release_pages();
    }
  }

  void finalize(size_t r) override {
    if (faces_) {
      finalize_openfoam(r);
    } else {
      finalize_vertex_average(r);
    }
  }

  void finalize_openfoam(size_t r) {
    out_.cells = {};  // the previous range was handed out: not part of this one's peak
    out_.volumes = {};
    out_.pos = 0;
    out_.first = faces_->cells().begin(r);
    size_t n = static_cast<size_t>(faces_->cells().end(r) - out_.first);
    HugeVector<FaceRec> recs = faces_->take(r);
    size_for_range(n, out_, scratch_);
    int64_t empty = centres_from_records({std::span<const FaceRec>(recs)}, 0, n, out_.cells, out_.volumes, scratch_);
    if (empty >= 0) fail_empty_cell(mesh_dir_, out_.first + empty, mesh_.n_cells);
  }

  void finalize_vertex_average(size_t r) {
    out_.cells = {};
    out_.volumes = {};
    out_.pos = 0;
    out_.first = point_recs_->cells().begin(r);
    size_t n = static_cast<size_t>(point_recs_->cells().end(r) - out_.first);
    HugeVector<PointRec> recs = point_recs_->take(r);
    std::sort(recs.begin(), recs.end(), [](const PointRec& a, const PointRec& b) {
      return a.cell != b.cell ? a.cell < b.cell : a.point < b.point;
    });
    out_.cells.assign(n, glm::dvec3(0.0));
    std::vector<int32_t> count(n, 0);
    const glm::dvec3* pts = points_->data();
    for (size_t i = 0; i < recs.size(); ++i) {
      if (i > 0 && recs[i].cell == recs[i - 1].cell && recs[i].point == recs[i - 1].point) continue;
      points_->touch(&recs[i].point, 1);
      out_.cells[recs[i].cell] += pts[recs[i].point];
      ++count[recs[i].cell];
    }
    for (size_t c = 0; c < n; ++c) {
      if (count[c] == 0) fail_empty_cell(mesh_dir_, out_.first + static_cast<int64_t>(c), mesh_.n_cells);
      out_.cells[c] /= static_cast<double>(count[c]);
    }
    points_->release_pages();
  }

  std::filesystem::path mesh_dir_;
  MeshInfo mesh_;
  ReadOptions opt_;
  std::unique_ptr<PointStore> points_;
  std::unique_ptr<Buckets<FaceRec>> faces_;
  std::unique_ptr<Buckets<PointRec>> point_recs_;
  CentreScratch scratch_;
};

// Starts with the ordered stream; on OrderViolation replaces it by the general one and skips
// the cells already handed out (both compute the same centres up to rounding order).
class FallbackCentreStream : public CentreStream {
 public:
  FallbackCentreStream(std::filesystem::path mesh_dir, MeshInfo mesh, ReadOptions opt, SharedFaces* share)
      : mesh_dir_(std::move(mesh_dir)),
        mesh_(std::move(mesh)),
        opt_(std::move(opt)),
        share_(share),
        impl_(make_ordered_centre_stream(mesh_dir_, mesh_, opt_, share)) {}

  bool next(std::vector<glm::dvec3>& out, size_t max_cells) override {
    if (!ordered_) return impl_->next(out, max_cells);
    try {
      bool more = impl_->next(out, max_cells);
      emitted_ += static_cast<int64_t>(out.size());
      return more;
    } catch (const OrderViolation&) {
      if (share_ && share_->enabled())
        throw FoamError(mesh_dir_.string() + ": the internal faces are not in upper-triangular order, "
                        "expected it (the owner and neighbour files changed while reading?)");
      ordered_ = false;
      impl_ = std::make_unique<CentreStreamImpl>(mesh_dir_, mesh_, opt_);
      for (int64_t skipped = 0; skipped < emitted_;) {
        if (!impl_->next(out, static_cast<size_t>(emitted_ - skipped)))
          throw FoamError(mesh_dir_.string() + ": the polyMesh files changed while reading");
        skipped += static_cast<int64_t>(out.size());
      }
      return impl_->next(out, max_cells);
    }
  }
  int64_t first_cell() const override { return impl_->first_cell(); }
  const std::vector<double>& volumes() const override { return impl_->volumes(); }

 private:
  std::filesystem::path mesh_dir_;
  MeshInfo mesh_;
  ReadOptions opt_;
  SharedFaces* share_;
  std::unique_ptr<CentreStream> impl_;
  bool ordered_ = true;
  int64_t emitted_ = 0;
};

bool ordered_stream_applies(const std::filesystem::path& mesh_dir, const MeshInfo& mesh, const ReadOptions& opt) {
  if (opt.centres != CentreMethod::openfoam || mesh.n_cells == 0) return false;
  // The header says it all (opening a FaceReader would also move its second cursor past the
  // offsets list: a decompression of it for a .gz file).
  Scanner sc(find_file(mesh_dir, "faces"), 1 << 16);
  const FoamHeader h = read_header(sc);
  // A text faceList cannot be skipped to its boundary part without parsing it.
  return h.binary && h.cls == "faceCompactList";
}

}  // namespace

std::unique_ptr<PointStore> open_points(const std::filesystem::path& mesh_dir, const MeshInfo& mesh,
                                        const ReadOptions& opt) {
  auto points = std::make_unique<PointStore>(find_file(mesh_dir, "points"), opt.memory_budget, opt.temp_dir);
  if (static_cast<int64_t>(points->size()) != mesh.n_points)
    throw FoamError(mesh_dir.string() + ": the points file changed while reading");
  return points;
}

std::unique_ptr<CentreStream> make_centre_stream(const std::filesystem::path& mesh_dir, const MeshInfo& mesh,
                                                 const ReadOptions& opt, SharedFaces* share) {
  ReadOptions o = opt;
  if (o.threads == 0) o.threads = std::max(1u, std::thread::hardware_concurrency());
  if (ordered_stream_applies(mesh_dir, mesh, o))
    return std::make_unique<FallbackCentreStream>(mesh_dir, mesh, o, share);
  return std::make_unique<CentreStreamImpl>(mesh_dir, mesh, o);
}

}  // namespace cfdtiles::foam
