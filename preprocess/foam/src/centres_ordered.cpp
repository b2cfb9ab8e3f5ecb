// Cell centres of a mesh in OpenFOAM's own face order, in one pass over the faces.
//
// OpenFOAM keeps internal faces in upper-triangular order (owner non-decreasing, neighbour >
// owner; the solvers' LDU addressing relies on it) and puts the boundary faces after them. So
// once the owner of the faces read so far has passed a cell range, no later face touches that
// range, except boundary faces, which are read first (a binary faceCompactList is skipped to
// its boundary part by length). A range is then complete and its centres are computed from
// its records, exactly as in the general stream (face_records.hpp), and handed out while the
// faces of the following ranges are still being read.
//
// Memory: the boundary records (in memory up to a sixteenth of the record budget, the highest
// ranges spill beyond it: they grow with the case, and RSS should not), the records of the
// open ranges (the current owner's and those its neighbours reach ahead; half the budget,
// spilling the farthest), one chunk of faces and a range of output. A banded mesh writes
// nothing to disk. Face geometry and range finalisation run on all reader threads (each face
// and each cell on its own: the output does not depend on the count). A mesh that breaks the
// order is detected while it is read: OrderViolation, and centres.cpp restarts with the
// general stream.
#include <algorithm>
#include <atomic>
#include <string>

#include "centres.hpp"
#include "face_records.hpp"
#include "mesh_files.hpp"
#include "parallel_for.hpp"
#include "point_store.hpp"
#include "range_records.hpp"

namespace cfdtiles::foam {
namespace {

constexpr size_t kChunk = 1 << 15;

struct FaceGeometry {
  glm::dvec3 centre;
  glm::dvec3 area;
};

class OrderedCentreStream : public CentreStream {
 public:
  OrderedCentreStream(std::filesystem::path mesh_dir, MeshInfo mesh, ReadOptions opt)
      : mesh_dir_(std::move(mesh_dir)), mesh_(std::move(mesh)), opt_(std::move(opt)), team_(opt_.threads) {}

  bool next(std::vector<glm::dvec3>& out, size_t max_cells) override {
    out.clear();
    if (!started_) start();
    while (out_.done()) {
      if (next_range_ >= n_ranges_) return false;
      while (owner_range_ <= next_range_ && read_internal_chunk()) {
      }
      finalize(next_range_++);
    }
    out_.hand_out(out, max_cells);
    return true;
  }
  int64_t first_cell() const override { return out_.handed; }

 private:
  void start() {
    started_ = true;
    if (mesh_.n_cells == 0) return;
    points_ = open_points(mesh_dir_, mesh_, opt_);
    const uint64_t avail = record_budget(opt_.memory_budget, points_->resident_bytes());
    // A range's records (about 2 per face) in an eighth of what records may use.
    double per_cell = 2.0 * sizeof(FaceRec) * static_cast<double>(mesh_.n_faces) / static_cast<double>(mesh_.n_cells);
    per_range_ = std::clamp<int64_t>(static_cast<int64_t>(static_cast<double>(avail) / 8 / std::max(per_cell, 1.0)), 64,
                                     int64_t{1} << 22);
    n_ranges_ = static_cast<size_t>((mesh_.n_cells + per_range_ - 1) / per_range_);
    // Expected records per range: its share of the faces, and a fifth more for the internal
    // faces whose neighbour lies in the next range (a record on each side).
    auto share = [&](int64_t faces, double margin) {
      return static_cast<size_t>(margin * static_cast<double>(faces) / static_cast<double>(n_ranges_)) + 1024;
    };
    boundary_ = std::make_unique<RangeRecords<FaceRec>>(
        n_ranges_, avail / 16, share(mesh_.n_faces - mesh_.n_internal_faces, 1.0), opt_.temp_dir);
    internal_ = std::make_unique<RangeRecords<FaceRec>>(n_ranges_, avail / 2, share(mesh_.n_internal_faces, 1.2),
                                                        opt_.temp_dir);
    read_boundary();
    faces_ = std::make_unique<FaceReader>(find_file(mesh_dir_, "faces"), mesh_.n_points);
    owner_ = std::make_unique<ListFile>(find_file(mesh_dir_, "owner"), Elem::label,
                                        std::vector<std::string>{"labelList"}, "owner");
    neighbour_ = std::make_unique<ListFile>(find_file(mesh_dir_, "neighbour"), Elem::label,
                                            std::vector<std::string>{"labelList"}, "neighbour");
    if (neighbour_->list().size() != mesh_.n_internal_faces)
      throw FoamError(mesh_dir_.string() + ": the polyMesh files changed while reading");
  }

  // Centre and area vector of every face of the chunk.
  void geometry(size_t n) {
    geo_.resize(n);
    const glm::dvec3* pts = points_->data();
    auto compute = [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i)
        face_centre_area(pts, labels_.data() + offsets_[i], static_cast<size_t>(offsets_[i + 1] - offsets_[i]),
                         geo_[i].centre, geo_[i].area);
    };
    if (points_->mapped()) {
      // The page accounting of the mapped points must see every page before it is read, and is
      // not thread-safe: the chunk's labels are touched first, on this thread. If the pages were
      // dropped meanwhile, the first faces' pages are no longer counted: touch again (counted
      // afresh); a chunk that alone passes the cap goes face by face, touching as it reads.
      const size_t n_labels = static_cast<size_t>(offsets_[n]);
      const uint64_t before = points_->releases();
      points_->touch(labels_.data(), n_labels);
      if (points_->releases() != before) {
        const uint64_t again = points_->releases();
        points_->touch(labels_.data(), n_labels);
        if (points_->releases() != again) {
          for (size_t i = 0; i < n; ++i) {
            points_->touch(labels_.data() + offsets_[i], static_cast<size_t>(offsets_[i + 1] - offsets_[i]));
            compute(i, i + 1);
          }
          return;
        }
      }
    }
    team_.run(n, compute);
  }

  void read_boundary() {
    const int64_t n_boundary = mesh_.n_faces - mesh_.n_internal_faces;
    FaceReader faces(find_file(mesh_dir_, "faces"), mesh_.n_points);
    ListFile owner(find_file(mesh_dir_, "owner"), Elem::label, {"labelList"}, "owner");
    if (faces.size() != mesh_.n_faces || owner.list().size() != mesh_.n_faces)
      throw FoamError(mesh_dir_.string() + ": the polyMesh files changed while reading");
    faces.skip(mesh_.n_internal_faces);
    owner.list().skip(static_cast<size_t>(mesh_.n_internal_faces));
    for (int64_t done = 0; done < n_boundary;) {
      size_t n = faces.next(kChunk, offsets_, labels_);
      if (n == 0) break;
      own_.resize(n);
      owner.list().read_labels(own_.data(), n, 0, mesh_.n_cells);
      geometry(n);
      for (size_t i = 0; i < n; ++i) {
        size_t r = range_of(own_[i]);
        boundary_->add(r, FaceRec{geo_[i].centre, geo_[i].area, local(own_[i], r), kNoCell});
      }
      done += static_cast<int64_t>(n);
    }
    faces.next(kChunk, offsets_, labels_);  // the closing checks of the faces file
    owner.list().finish();
  }

  // One chunk of internal faces into the open ranges; false when there were none left.
  bool read_internal_chunk() {
    if (face_ >= mesh_.n_internal_faces) {
      if (!neighbour_done_) {
        neighbour_->list().finish();
        neighbour_done_ = true;
      }
      owner_range_ = n_ranges_;  // every range is complete
      return false;
    }
    size_t want = static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(kChunk), mesh_.n_internal_faces - face_));
    size_t n = faces_->next(want, offsets_, labels_);
    if (n != want) throw FoamError(mesh_dir_.string() + ": the faces file changed while reading");
    own_.resize(n);
    nei_.resize(n);
    owner_->list().read_labels(own_.data(), n, 0, mesh_.n_cells);
    neighbour_->list().read_labels(nei_.data(), n, 0, mesh_.n_cells);
    for (size_t i = 0; i < n; ++i)
      if (own_[i] < last_owner_ || nei_[i] <= own_[i])
        throw OrderViolation{};
      else
        last_owner_ = own_[i];
    geometry(n);
    for (size_t i = 0; i < n; ++i) {
      size_t ro = range_of(own_[i]), rn = range_of(nei_[i]);
      FaceRec rec{geo_[i].centre, geo_[i].area, local(own_[i], ro), rn == ro ? local(nei_[i], rn) : kNoCell};
      internal_->add(ro, rec);
      if (rn != ro) internal_->add(rn, FaceRec{rec.centre, rec.area, kNoCell, local(nei_[i], rn)});
    }
    face_ += static_cast<int64_t>(n);
    owner_range_ = range_of(last_owner_);
    return true;
  }

  void finalize(size_t r) {
    // out_.cells keeps its capacity: the previous range was copied out by next(), and a fresh
    // buffer per range would be faulted in and zeroed again.
    out_.pos = 0;
    out_.first = static_cast<int64_t>(r) * per_range_;
    size_t n = static_cast<size_t>(std::min(mesh_.n_cells, out_.first + per_range_) - out_.first);
    internal_->take(r, recs_);
    boundary_->take(r, brecs_);
    size_for_range(n, out_.cells, scratch_);
    // Cells split between the threads; each scans all the records for its own cells.
    std::atomic<int64_t> empty{-1};
    team_.run(
        n,
        [&](size_t lo, size_t hi) {
          int64_t e = centres_from_records({std::span<const FaceRec>(recs_), std::span<const FaceRec>(brecs_)}, lo, hi,
                                           out_.cells, scratch_);
          int64_t none = -1;
          if (e >= 0) empty.compare_exchange_strong(none, e);
        },
        4096, 1);
    if (empty >= 0)
      throw FoamError(mesh_dir_.string() + ": cell " + std::to_string(out_.first + empty.load()) +
                      " has no faces (owner/neighbour never name it), expected every cell below " +
                      std::to_string(mesh_.n_cells) + " to have faces");
    if (r + 1 == n_ranges_) points_.reset();
  }

  size_t range_of(int64_t cell) const { return static_cast<size_t>(cell / per_range_); }
  uint32_t local(int64_t cell, size_t r) const {
    return static_cast<uint32_t>(cell - static_cast<int64_t>(r) * per_range_);
  }

  std::filesystem::path mesh_dir_;
  MeshInfo mesh_;
  ReadOptions opt_;
  ParallelFor team_;
  bool started_ = false;
  std::unique_ptr<PointStore> points_;
  int64_t per_range_ = 1;
  size_t n_ranges_ = 0;
  std::unique_ptr<RangeRecords<FaceRec>> boundary_, internal_;
  std::unique_ptr<FaceReader> faces_;
  std::unique_ptr<ListFile> owner_, neighbour_;
  bool neighbour_done_ = false;
  int64_t face_ = 0;        // internal faces read
  int64_t last_owner_ = 0;  // owner of the last internal face read
  size_t owner_range_ = 0;  // its range: every range below it is complete
  std::vector<int64_t> offsets_, labels_, own_, nei_;
  std::vector<FaceGeometry> geo_;
  HugeVector<FaceRec> recs_, brecs_;
  CentreScratch scratch_;
  size_t next_range_ = 0;
  RangeOutput out_;
};

}  // namespace

std::unique_ptr<CentreStream> make_ordered_centre_stream(const std::filesystem::path& mesh_dir, const MeshInfo& mesh,
                                                         const ReadOptions& opt) {
  return std::make_unique<OrderedCentreStream>(mesh_dir, mesh, opt);
}

}  // namespace cfdtiles::foam
