// The gradient strategy for OpenFOAM's own face order (internal faces by owner, neighbour
// above the owner, boundary faces after them). A cell's internal sums are complete once the
// faces' owner has passed it; its boundary faces (read first, kept sorted by owner) are then
// added, in face order, as OpenFOAM adds them after the internal ones. With a cellLimited
// scheme a face is limited once its neighbour's gradient is complete (a queue of faces between
// the two fronts), and a cell's result is written once its own faces are limited. Only the rows
// of the cells between the lowest unfinished cell and the highest neighbour reached are held:
// for a banded mesh a few planes of cells, read from the geometry file and the fields in order.
// When the rows' centres come from the ordered centre stream, the faces come from it too, with
// the centre and area it computed for them (shared_faces.hpp): this pass then reads neither the
// faces file nor the points.
#include <algorithm>
#include <deque>

#include "cfdtiles/work_team.hpp"
#include "geometry.hpp"
#include "grad_io.hpp"
#include "grad_strategies.hpp"

namespace cfdtiles::foam {
namespace {

// Rows of cells [begin, end) in a ring buffer.
class RowWindow {
 public:
  RowWindow(size_t row, uint64_t max_bytes) : row_(row), max_rows_(std::max<uint64_t>(max_bytes / (row * 8), 1024)) {
    grow(1024);
  }
  int64_t begin() const { return base_; }
  int64_t end() const { return base_ + static_cast<int64_t>(count_); }
  uint64_t bytes() const { return static_cast<uint64_t>(buf_.size()) * sizeof(double); }
  double* at(int64_t cell) { return &buf_[((head_ + static_cast<size_t>(cell - base_)) & mask_) * row_]; }
  void extend_to(int64_t cell_end, RowSource& rows) {
    while (end() < cell_end) {
      const size_t n = static_cast<size_t>(std::min<int64_t>(cell_end - end(), 4096));
      while (count_ + n > cap_) {
        if (cap_ * 2 > max_rows_)
          throw FoamError("gradient window: more than " + std::to_string(max_rows_) +
                          " cells between the lowest unfinished cell and the highest neighbour (the face scan said fewer)");
        grow(cap_ * 2);
      }
      tmp_.resize(n * row_);
      rows.next(n, tmp_.data());
      for (size_t i = 0; i < n; ++i) std::copy_n(&tmp_[i * row_], row_, at(end() + static_cast<int64_t>(i)));
      count_ += n;
    }
  }
  void drop_until(int64_t cell) {
    const auto n = static_cast<size_t>(cell - base_);
    head_ = (head_ + n) & mask_;
    base_ = cell;
    count_ -= n;
  }

 private:
  void grow(size_t cap) {
    std::vector<double> next(cap * row_);
    for (size_t i = 0; i < count_; ++i) std::copy_n(at(base_ + static_cast<int64_t>(i)), row_, &next[i * row_]);
    buf_.swap(next);
    cap_ = cap;
    mask_ = cap - 1;
    head_ = 0;
  }
  size_t row_;
  uint64_t max_rows_;
  std::vector<double> buf_, tmp_;
  size_t cap_ = 0, mask_ = 0, head_ = 0, count_ = 0;
  int64_t base_ = 0;
};

struct BoundaryFace {
  int64_t owner;
  uint32_t patch, local;
  glm::dvec3 sf, cf;
};

struct QueuedFace {  // an internal face waiting for its neighbour's gradient (limiter)
  int64_t own, nei;
  glm::dvec3 cf;
};

class WindowPasses : public GradStrategyImpl {
 public:
  explicit WindowPasses(const GradPass& p)
      : p_(p), mesh_(*p.mesh), layout_(p.inputs), ops_(p, layout_), team_(std::max(1u, p.threads)), rows_(p, layout_) {
    shared_ = p.centres && p.shared_faces && p.shared_faces->available();
    uint64_t point_bytes = 0;
    if (shared_) {
      // The queued faces may take the memory the points would have taken here (use_window()
      // counts the same).
      point_bytes = std::min<uint64_t>(static_cast<uint64_t>(mesh_.n_points) * 24, p.memory_budget / 4);
      p.shared_faces->enable(point_bytes);
    } else {
      points_ = std::make_unique<PointStore>(find_file(p.mesh_dir, "points"), p.memory_budget, p.temp_dir);
      if (static_cast<int64_t>(points_->size()) != mesh_.n_points)
        throw FoamError(p.mesh_dir.string() + ": the points file changed while reading");
      point_bytes = points_->resident_bytes();
      chunks_ = std::make_unique<FaceChunks>(p_.mesh_dir, mesh_, 0, mesh_.n_internal_faces);
    }
    cap_ = row_memory(p, point_bytes);
    window_ = std::make_unique<RowWindow>(layout_.size, cap_);
    limited_ = layout_.limited();
  }

  // One chunk of internal faces, and the cells it finishes.
  bool step(GradChunk& out) override {
    if (!boundary_read_) {
      read_boundary();
      boundary_read_ = true;
    }
    CellOutput cells(ops_, out);
    out_ = &cells;
    FaceChunk& c = chunk_;
    if (!next_chunk(c)) {
      window_->extend_to(mesh_.n_cells, rows_);
      rows_.finish();
      finish_sums(mesh_.n_cells);
      limit_queue();
      points_.reset();
      return false;
    }
    int64_t top = 0;
    for (size_t i = 0; i < c.n; ++i) {
      if (c.own[i] < last_owner_ || c.nei[i] <= c.own[i])
        throw FoamError(p_.mesh_dir.string() + ": internal face " + std::to_string(c.first + static_cast<int64_t>(i)) +
                        " breaks the upper-triangular order the face scan found");
      last_owner_ = c.own[i];
      top = std::max(top, c.nei[i]);
    }
    window_->extend_to(top + 1, rows_);
    internal(c);
    finish_sums(c.own[c.n - 1]);
    limit_queue();
    return true;
  }

 private:
  // The next chunk of internal faces: from the files, or from the centre stream (its faces
  // with their geometry in shared_chunk_).
  bool next_chunk(FaceChunk& c) {
    if (!shared_) return chunks_->next(c);
    c.first = faces_taken_;
    if (!p_.shared_faces->pop(shared_chunk_)) {
      if (faces_taken_ != mesh_.n_internal_faces)
        throw FoamError(p_.mesh_dir.string() + ": the centre stream handed on " + std::to_string(faces_taken_) +
                        " internal faces, expected " + std::to_string(mesh_.n_internal_faces));
      return false;
    }
    c.n = c.n_internal = shared_chunk_.size();
    c.own.resize(c.n);
    c.nei.resize(c.n);
    for (size_t i = 0; i < c.n; ++i) {
      c.own[i] = shared_chunk_[i].own;
      c.nei[i] = shared_chunk_[i].nei;
    }
    faces_taken_ += static_cast<int64_t>(c.n);
    return true;
  }

  void geometry(const FaceChunk& c, size_t i, glm::dvec3& sf, glm::dvec3& cf) const {
    face_centre_area(points_->data(), c.labels.data() + c.offsets[i],
                     static_cast<size_t>(c.offsets[i + 1] - c.offsets[i]), cf, sf);
  }

  // Runs fn(b, e) on all threads when the chunk's points are counted as mapped (see the table
  // strategy), face by face otherwise.
  template <class Fn>
  void over_faces(const FaceChunk& c, Fn&& fn) {
    if (!points_) {  // faces with their geometry from the centre stream
      team_.run(c.n, fn, 1024);
      return;
    }
    const uint64_t before = points_->releases();
    points_->touch(c.labels.data(), static_cast<size_t>(c.offsets[c.n]));
    if (points_->releases() == before) {
      team_.run(c.n, fn, 1024);
      return;
    }
    for (size_t i = 0; i < c.n; ++i) {
      points_->touch(c.labels.data() + c.offsets[i], static_cast<size_t>(c.offsets[i + 1] - c.offsets[i]));
      fn(i, i + 1);
    }
  }

  // The boundary faces' geometry and patch, sorted by owner (in face order per owner).
  void read_boundary() {
    const int64_t n = mesh_.n_faces - mesh_.n_internal_faces;
    boundary_.resize(static_cast<size_t>(n));
    PatchCursor patches(mesh_);
    auto place = [&](size_t at, int64_t face, int64_t owner) {
      const auto [pt, local] = patches.at(face, p_.mesh_dir);
      boundary_[at].owner = owner;
      boundary_[at].patch = static_cast<uint32_t>(pt);
      boundary_[at].local = static_cast<uint32_t>(local);
    };
    if (shared_) {
      // The centre stream hands on its boundary faces first, then the internal ones.
      for (size_t at = 0; at < boundary_.size();) {
        if (!p_.shared_faces->pop(shared_chunk_) || at + shared_chunk_.size() > boundary_.size())
          throw FoamError(p_.mesh_dir.string() + ": the centre stream did not hand on the " + std::to_string(n) +
                          " boundary faces first");
        for (const SharedFace& f : shared_chunk_) {
          place(at, mesh_.n_internal_faces + static_cast<int64_t>(at), f.own);
          boundary_[at].sf = f.area;
          boundary_[at].cf = f.centre;
          ++at;
        }
      }
    } else {
      FaceChunks chunks(p_.mesh_dir, mesh_, mesh_.n_internal_faces, mesh_.n_faces);
      FaceChunk c;
      while (chunks.next(c)) {
        const auto at = static_cast<size_t>(c.first - mesh_.n_internal_faces);
        for (size_t i = 0; i < c.n; ++i) place(at + i, c.first + static_cast<int64_t>(i), c.own[i]);
        over_faces(c, [&](size_t b, size_t e) {
          for (size_t i = b; i < e; ++i) geometry(c, i, boundary_[at + i].sf, boundary_[at + i].cf);
        });
      }
    }
    std::stable_sort(boundary_.begin(), boundary_.end(),
                     [](const BoundaryFace& a, const BoundaryFace& b) { return a.owner < b.owner; });
  }

  // A chunk of internal faces: fluxes on all threads, sums in face order.
  void internal(const FaceChunk& c) {
    cf_.resize(c.n);
    flux_.resize(ops_.inputs());
    for (size_t f = 0; f < ops_.inputs(); ++f) flux_[f].resize(c.n * ops_.per_face(f));
    over_faces(c, [&](size_t b, size_t e) {
      std::vector<double*> out(ops_.inputs());
      glm::dvec3 sf;
      for (size_t i = b; i < e; ++i) {
        if (shared_) {
          sf = shared_chunk_[i].area;
          cf_[i] = shared_chunk_[i].centre;
        } else {
          geometry(c, i, sf, cf_[i]);
        }
        for (size_t f = 0; f < out.size(); ++f) out[f] = &flux_[f][i * ops_.per_face(f)];
        ops_.internal_fluxes(sf, cf_[i], window_->at(c.own[i]), window_->at(c.nei[i]), out);
      }
    });
    for (size_t i = 0; i < c.n; ++i) {
      double* ro = window_->at(c.own[i]);
      double* rn = window_->at(c.nei[i]);
      for (size_t f = 0; f < ops_.inputs(); ++f) ops_.add_internal(f, ro, rn, &flux_[f][i * ops_.per_face(f)]);
      if (limited_) queue_.push_back({c.own[i], c.nei[i], cf_[i]});
    }
  }

  // Cells below `upto` have all their internal faces summed: add their boundary faces.
  void finish_sums(int64_t upto) {
    window_->extend_to(upto, rows_);
    double flux[9], other[3];
    for (; summed_ < upto; ++summed_) {
      double* row = window_->at(summed_);
      for (; sums_cursor_ < boundary_.size() && boundary_[sums_cursor_].owner == summed_; ++sums_cursor_) {
        const BoundaryFace& b = boundary_[sums_cursor_];
        for (size_t f = 0; f < ops_.inputs(); ++f)
          if (ops_.boundary_flux(f, b.patch, b.local, b.sf, b.cf, row, flux, other))
            ops_.add_boundary(f, row, flux, other);
      }
    }
    if (!limited_) write_until(summed_);
  }

  // Limits the queued faces whose two cells have their gradients; then the cells none of whose
  // faces is still queued are finished (their boundary faces limit them too) and written.
  void limit_queue() {
    if (!limited_) return;
    size_t ready = 0;
    while (ready < queue_.size() && queue_[ready].nei < summed_) ++ready;
    const size_t width = 2 * 3;
    ex_.resize(ready * ops_.inputs() * width);
    team_.run(ready, [&](size_t b, size_t e) {
      for (size_t i = b; i < e; ++i)
        for (size_t f = 0; f < ops_.inputs(); ++f) {
          if (!ops_.limited(f)) continue;
          double* ex = &ex_[(i * ops_.inputs() + f) * width];
          ops_.extrapolate(f, queue_[i].cf, window_->at(queue_[i].own), ex);
          ops_.extrapolate(f, queue_[i].cf, window_->at(queue_[i].nei), ex + 3);
        }
    }, 4096);
    for (size_t i = 0; i < ready; ++i)
      for (size_t f = 0; f < ops_.inputs(); ++f) {
        if (!ops_.limited(f)) continue;
        const double* ex = &ex_[(i * ops_.inputs() + f) * width];
        ops_.limit(f, window_->at(queue_[i].own), ex);
        ops_.limit(f, window_->at(queue_[i].nei), ex + 3);
      }
    queue_.erase(queue_.begin(), queue_.begin() + static_cast<std::ptrdiff_t>(ready));
    const int64_t done = queue_.empty() ? summed_ : std::min(queue_.front().own, summed_);
    double ex[3];
    for (int64_t cell = written_; cell < done; ++cell) {
      double* row = window_->at(cell);
      for (; limit_cursor_ < boundary_.size() && boundary_[limit_cursor_].owner == cell; ++limit_cursor_) {
        const BoundaryFace& b = boundary_[limit_cursor_];
        for (size_t f = 0; f < ops_.inputs(); ++f) {
          if (!ops_.limited(f) || p_.inputs[f].patches[b.patch].rule == PatchValues::none) continue;
          ops_.extrapolate(f, b.cf, row, ex);
          ops_.limit(f, row, ex);
        }
      }
    }
    write_until(done);
  }

  void write_until(int64_t cell) {
    for (; written_ < cell; ++written_) out_->write(window_->at(written_));
    window_->drop_until(written_);
  }

  const GradPass& p_;
  const MeshInfo& mesh_;
  RowLayout layout_;
  GradOps ops_;
  WorkTeam team_;
  RowSource rows_;
  CellOutput* out_ = nullptr;
  std::unique_ptr<PointStore> points_;
  std::unique_ptr<FaceChunks> chunks_;  // the internal faces from the files (not shared_)
  bool shared_ = false;
  std::vector<SharedFace> shared_chunk_;
  int64_t faces_taken_ = 0;
  FaceChunk chunk_;
  bool boundary_read_ = false;
  std::unique_ptr<RowWindow> window_;
  uint64_t cap_ = 0;
  bool limited_ = false;
  std::vector<BoundaryFace> boundary_;
  std::deque<QueuedFace> queue_;
  int64_t last_owner_ = 0;
  int64_t summed_ = 0;   // cells below have their sums (internal and boundary faces)
  int64_t written_ = 0;  // cells below are written (and out of the window)
  size_t sums_cursor_ = 0, limit_cursor_ = 0;
  std::vector<glm::dvec3> cf_;
  std::vector<std::vector<double>> flux_;
  std::vector<double> ex_;
};

}  // namespace

std::unique_ptr<GradStrategyImpl> make_grad_window(const GradPass& pass) { return std::make_unique<WindowPasses>(pass); }

}  // namespace cfdtiles::foam
