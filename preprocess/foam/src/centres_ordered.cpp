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
// general stream. With a SharedFaces (shared_faces.hpp) that a consumer enabled, every chunk of
// faces (the boundary ones first, as read) is also handed on with its geometry, and the
// consumer may make the stream read ahead.
#include <algorithm>
#include <atomic>
#include <functional>
#include <string>

#include "centres.hpp"
#include "cfdtiles/work_team.hpp"
#include "face_records.hpp"
#include "mesh_files.hpp"
#include "point_store.hpp"
#include "range_records.hpp"
#include "shared_faces.hpp"

namespace cfdtiles::foam {
namespace {

constexpr size_t kChunk = 1 << 15;

// One chunk of faces as read from the files: CSR point labels, owners and (internal faces)
// neighbours, and where each face's records go (make_room()).
struct FaceChunk {
  std::vector<int64_t> offsets, labels, own, nei;
  std::vector<uint32_t> slot_own, slot_nei;
  size_t n = 0;
  int64_t last_owner = 0;
};

class OrderedCentreStream : public RangeCentreStream {
 public:
  OrderedCentreStream(std::filesystem::path mesh_dir, MeshInfo mesh, ReadOptions opt, SharedFaces* share)
      : mesh_dir_(std::move(mesh_dir)), mesh_(std::move(mesh)), opt_(std::move(opt)), team_(opt_.threads), share_(share) {
    if (share_) share_->attach([this] { return read_ahead(); });
  }
  ~OrderedCentreStream() override {
    if (share_) share_->attach(nullptr);
  }


 private:
  // The consumer of the shared faces wants the next chunk before the centres need it.
  bool read_ahead() {
    start_once();
    return mesh_.n_cells > 0 && read_internal_chunk();
  }

  size_t ranges() const override { return n_ranges_; }

  void start() override {
    if (mesh_.n_cells == 0) return;
    points_ = open_points(mesh_dir_, mesh_, opt_);
    const uint64_t avail = record_budget(opt_.memory_budget, points_->resident_bytes());
    // A range's records (about 2 per face) in an eighth of what records may use.
    double per_cell = 2.0 * sizeof(FaceRec) * static_cast<double>(mesh_.n_faces) / static_cast<double>(mesh_.n_cells);
    cells_ = CellRanges{mesh_.n_cells,
                        std::clamp<int64_t>(static_cast<int64_t>(static_cast<double>(avail) / 8 / std::max(per_cell, 1.0)),
                                            64, int64_t{1} << 22)};
    n_ranges_ = cells_.count();
    count_.assign(n_ranges_, 0);
    dest_.assign(n_ranges_, nullptr);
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

  // Counts, on this thread and in face order, the records each face of the chunk adds to each
  // range (a range's records must stay in face order: the sums of finalize() keep it), and
  // makes room for them, so that start_geometry() can write them from any thread.
  void make_room(RangeRecords<FaceRec>& recs, FaceChunk& c, bool internal) {
    const size_t n = c.n;
    c.slot_own.resize(n);
    c.slot_nei.resize(internal ? n : 0);
    touched_.clear();
    auto count = [&](size_t r) {
      if (count_[r] == 0) touched_.push_back(r);
      return count_[r]++;
    };
    for (size_t i = 0; i < n; ++i) {
      const size_t ro = cells_.range_of(c.own[i]);
      c.slot_own[i] = count(ro);
      if (internal) {
        const size_t rn = cells_.range_of(c.nei[i]);
        c.slot_nei[i] = rn == ro ? 0 : count(rn);
      }
    }
    for (size_t r : touched_) {
      dest_[r] = recs.extend(r, count_[r]);
      count_[r] = 0;
    }
  }

  // Starts computing the centre and area vector of every face of the chunk, written as its
  // records (make_room()), on the team's workers; team_.wait() (or a Join) finishes it, with
  // the caller's help. The chunk and its records must not change until then.
  void start_geometry(const FaceChunk& c, bool internal) {
    const glm::dvec3* pts = points_->data();
    SharedFace* shared = nullptr;
    if (share_ && share_->enabled()) {
      shared_.resize(c.n);
      shared = shared_.data();
    }
    compute_ = [this, &c, pts, internal, shared](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) {
        FaceRec rec;
        face_centre_area(pts, c.labels.data() + c.offsets[i], static_cast<size_t>(c.offsets[i + 1] - c.offsets[i]),
                         rec.centre, rec.area);
        const int64_t nei = internal ? c.nei[i] : int64_t{-1};
        place_face(rec, c.own[i], nei, cells_, [&](size_t range, const FaceRec& r, bool owner_side) {
          dest_[range][owner_side ? c.slot_own[i] : c.slot_nei[i]] = r;
        });
        if (shared) shared[i] = SharedFace{rec.centre, rec.area, c.own[i], nei};
      }
    };
    if (points_->mapped()) {
      // The page accounting of the mapped points must see every page before it is read, and is
      // not thread-safe: the chunk's labels are touched first, on this thread. If the pages were
      // dropped meanwhile, the first faces' pages are no longer counted: touch again (counted
      // afresh); a chunk that alone passes the cap goes face by face, touching as it reads.
      const size_t n_labels = static_cast<size_t>(c.offsets[c.n]);
      const uint64_t before = points_->releases();
      points_->touch(c.labels.data(), n_labels);
      if (points_->releases() != before) {
        const uint64_t again = points_->releases();
        points_->touch(c.labels.data(), n_labels);
        if (points_->releases() != again) {
          for (size_t i = 0; i < c.n; ++i) {
            points_->touch(c.labels.data() + c.offsets[i], static_cast<size_t>(c.offsets[i + 1] - c.offsets[i]));
            compute_(i, i + 1);
          }
          team_.start(0, compute_);  // nothing left: wait() returns at once
          return;
        }
      }
    }
    team_.start(c.n, compute_);
  }

  void read_boundary() {
    const int64_t n_boundary = mesh_.n_faces - mesh_.n_internal_faces;
    FaceReader faces(find_file(mesh_dir_, "faces"), mesh_.n_points);
    ListFile owner(find_file(mesh_dir_, "owner"), Elem::label, {"labelList"}, "owner");
    if (faces.size() != mesh_.n_faces || owner.list().size() != mesh_.n_faces)
      throw FoamError(mesh_dir_.string() + ": the polyMesh files changed while reading");
    faces.skip(mesh_.n_internal_faces);
    owner.list().skip(static_cast<size_t>(mesh_.n_internal_faces));
    FaceChunk& c = chunk_;
    for (int64_t done = 0; done < n_boundary;) {
      c.n = faces.next(kChunk, c.offsets, c.labels);
      if (c.n == 0) break;
      c.own.resize(c.n);
      owner.list().read_labels(c.own.data(), c.n, 0, mesh_.n_cells);
      make_room(*boundary_, c, false);
      start_geometry(c, false);
      team_.wait();
      boundary_->settle();
      if (share_ && share_->enabled()) share_->push(shared_.data(), c.n);
      done += static_cast<int64_t>(c.n);
    }
    faces.next(kChunk, c.offsets, c.labels);  // the closing checks of the faces file
    owner.list().finish();
  }

  // One chunk of internal faces into the open ranges; false when there were none left. The
  // next chunk is read from the files while the workers compute this one's geometry (on 2
  // cores the reading was a third of the stream and ran alone).
  bool read_internal_chunk() {
    if (!ahead_ && !parse_internal(chunk_)) {
      if (!neighbour_done_) {
        neighbour_->list().finish();
        neighbour_done_ = true;
      }
      owner_range_ = n_ranges_;  // every range is complete
      return false;
    }
    if (ahead_) std::swap(chunk_, ahead_chunk_);
    make_room(*internal_, chunk_, true);
    start_geometry(chunk_, true);
    {
      WorkTeam::Join join(team_);
      ahead_ = parse_internal(ahead_chunk_);
      join.wait();
    }
    internal_->settle();
    if (share_ && share_->enabled()) share_->push(shared_.data(), chunk_.n);
    owner_range_ = cells_.range_of(chunk_.last_owner);
    return true;
  }

  // Reads the next chunk of internal faces and checks their order; false when none is left.
  bool parse_internal(FaceChunk& c) {
    if (face_ >= mesh_.n_internal_faces) return false;
    size_t want = static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(kChunk), mesh_.n_internal_faces - face_));
    c.n = faces_->next(want, c.offsets, c.labels);
    if (c.n != want) throw FoamError(mesh_dir_.string() + ": the faces file changed while reading");
    c.own.resize(c.n);
    c.nei.resize(c.n);
    owner_->list().read_labels(c.own.data(), c.n, 0, mesh_.n_cells);
    neighbour_->list().read_labels(c.nei.data(), c.n, 0, mesh_.n_cells);
    for (size_t i = 0; i < c.n; ++i)
      if (c.own[i] < last_owner_ || c.nei[i] <= c.own[i])
        throw OrderViolation{};
      else
        last_owner_ = c.own[i];
    c.last_owner = last_owner_;
    face_ += static_cast<int64_t>(c.n);
    return true;
  }

  void finalize(size_t r) override {
    while (owner_range_ <= r && read_internal_chunk()) {  // until the owners have passed range r
    }
    // out_.cells keeps its capacity: the previous range was copied out by next(), and a fresh
    // buffer per range would be faulted in and zeroed again.
    out_.pos = 0;
    out_.first = cells_.begin(r);
    size_t n = static_cast<size_t>(cells_.end(r) - out_.first);
    internal_->take(r, recs_);
    boundary_->take(r, brecs_);
    size_for_range(n, out_, scratch_);
    // Cells split between the threads; each scans all the records for its own cells.
    std::atomic<int64_t> empty{-1};
    team_.run(
        n,
        [&](size_t lo, size_t hi) {
          int64_t e = centres_from_records({std::span<const FaceRec>(recs_), std::span<const FaceRec>(brecs_)}, lo, hi,
                                           out_.cells, out_.volumes, scratch_);
          int64_t none = -1;
          if (e >= 0) empty.compare_exchange_strong(none, e);
        },
        4096, 1);
    if (empty >= 0) fail_empty_cell(mesh_dir_, out_.first + empty.load(), mesh_.n_cells);
    if (r + 1 == n_ranges_) points_.reset();
  }

  std::filesystem::path mesh_dir_;
  MeshInfo mesh_;
  ReadOptions opt_;
  WorkTeam team_;
  std::unique_ptr<PointStore> points_;
  CellRanges cells_;
  size_t n_ranges_ = 0;  // cells_.count() once started
  std::unique_ptr<RangeRecords<FaceRec>> boundary_, internal_;
  std::unique_ptr<FaceReader> faces_;
  std::unique_ptr<ListFile> owner_, neighbour_;
  bool neighbour_done_ = false;
  int64_t face_ = 0;        // internal faces read
  int64_t last_owner_ = 0;  // owner of the last internal face read
  size_t owner_range_ = 0;  // range of the last owner whose records are in: every range below is complete
  FaceChunk chunk_;         // the chunk whose records are being written
  FaceChunk ahead_chunk_;   // the next one, read meanwhile
  bool ahead_ = false;      // ahead_chunk_ holds a chunk
  std::function<void(size_t, size_t)> compute_;  // start_geometry()'s loop body
  SharedFaces* share_ = nullptr;
  std::vector<SharedFace> shared_;  // the chunk's faces for share_
  // make_room(): records per range in the chunk (zero between chunks), the ranges it reached,
  // and where their new records go.
  std::vector<uint32_t> count_;
  std::vector<size_t> touched_;
  std::vector<FaceRec*> dest_;
  HugeVector<FaceRec> recs_, brecs_;
  CentreScratch scratch_;
};

}  // namespace

std::unique_ptr<CentreStream> make_ordered_centre_stream(const std::filesystem::path& mesh_dir, const MeshInfo& mesh,
                                                         const ReadOptions& opt, SharedFaces* share) {
  return std::make_unique<OrderedCentreStream>(mesh_dir, mesh, opt, share);
}

}  // namespace cfdtiles::foam
